#pragma once
// Simulated GNSS outages and the errors that matter for them. The publisher of rtk-imu-walk
// (rtklibexplorer GNSS_IMU, walk_config.py) uses GNSS for the first 25 s, then removes it for 15 s,
// restores it for 30 s (twice the outage), removes it again ..., and stops outages 45 s before the last
// fix; the coasting solution at the end of each outage is compared with the RTK track. Times are
// seconds on the clock of the trajectory and the fixes (t_ns * 1e-9). Pure functions.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav::gnss {

/// Outages of outage_s, the first starting first_outage_s after origin_s, separated by between_s of
/// GNSS; none after last_s (an outage running past last_s is cut there). All in s.
struct OutageSchedule {
  double origin_s = 0.0;         ///< schedule origin (e.g. the first fix), s
  double first_outage_s = 25.0;  ///< GNSS in use from origin_s for this long, s
  double outage_s = 15.0;        ///< length of each outage, s (0 = no outages)
  double between_s = 30.0;       ///< GNSS in use between outages, s
  double last_s = std::numeric_limits<double>::infinity();  ///< no outage after this time, s
};
/// The publisher's schedule for a record whose fixes span [first_fix_s, last_fix_s]: outages of
/// outage_s from first_fix_s + 25 s, 2 * outage_s apart, none in the last 45 s.
OutageSchedule publisher_schedule(double first_fix_s, double last_fix_s, double outage_s = 15.0);
/// Throws std::invalid_argument for negative or non-finite lengths, or between_s <= 0 with outage_s > 0.
void validate(const OutageSchedule& s);

/// True when a fix at t_s (s) is used (outside every outage). Outages are half-open [start, end).
bool fix_in_use(const OutageSchedule& s, double t_s);

struct Outage {
  double start_s = 0.0;  ///< s
  double end_s = 0.0;    ///< s
};
/// The outages that start before until_s (s), in order (the last one cut at last_s).
std::vector<Outage> outages(const OutageSchedule& s, double until_s);

/// The fixes a navigator receives under the schedule (those with fix_in_use at f.t_ns).
std::vector<PositionFix> fixes_in_use(const OutageSchedule& s, std::span<const PositionFix> fixes);

/// Horizontal error at the end of one outage: the last trajectory sample before the end (before any
/// fix can have corrected it) against the reference track linearly interpolated to that sample's time
/// between the two bracketing reference fixes (each within max_ref_gap_s of it).
struct OutageError {
  Outage outage;
  double t_eval_s = 0.0;           ///< time of the trajectory sample evaluated, s
  double horizontal_error_m = 0.0; ///< |p_traj - p_ref| over x and y, m
  double ref_sigma_h_m = 0.0;      ///< larger horizontal 1-sigma sqrt(sx^2 + sy^2) of the two fixes, m
  double duration_s = 0.0;         ///< outage length, s
};
struct OutageReport {
  std::vector<OutageError> outages;  ///< those with a trajectory and a reference at their end
  double mean_m = 0.0;               ///< mean horizontal error, m (0 when none)
  double max_m = 0.0;                ///< m
  double rms_m = 0.0;                ///< m
};
/// t_ns (strictly increasing) and p_nb_n (m) of the same length: the navigated trajectory in the frame
/// of the reference fixes (reference: p_nb_n of each fix, e.g. RTK-fixed epochs, sorted by time).
/// Outages whose end lies outside the trajectory, or without reference fixes within max_ref_gap_s on
/// both sides of the evaluated time, are left out. Throws std::invalid_argument when the lengths differ
/// or times do not increase.
OutageReport outage_end_errors(const OutageSchedule& s, std::span<const std::int64_t> t_ns,
                               std::span<const Eigen::Vector3d> p_nb_n, std::span<const PositionFix> reference,
                               double max_ref_gap_s = 0.3);

/// The reference track at at_ns, m: a fix at at_ns itself (the first of repeated times), else
/// nav::interpolate_between of the bracketing fixes (sorted by time) when each is within max_gap_s (s) of
/// at_ns; nullopt otherwise. sigma_h_m: the fix's horizontal sigma, or the larger of the two, m.
std::optional<Eigen::Vector3d> reference_at(std::span<const PositionFix> reference, std::int64_t at_ns,
                                            double max_gap_s, double* sigma_h_m = nullptr);

/// The track against the fixes it was fused with: per fix, the horizontal error of the interpolated
/// trajectory normalised by the fix's horizontal sigma, and the fractions within 1, 2 and 3 sigma
/// (docs/nav_aiding.md gives the fractions a consistent 2-D Gaussian error reaches).
struct TrackVsFixes {
  std::size_t fixes = 0;              ///< fixes inside the trajectory's time span
  double rms_horizontal_m = 0.0;      ///< m
  double max_horizontal_m = 0.0;      ///< m
  double median_sigma_h_m = 0.0;      ///< median fix horizontal 1-sigma, m
  double within_1sigma = 0.0;         ///< fraction of fixes with error <= 1 * sigma_h
  double within_2sigma = 0.0;
  double within_3sigma = 0.0;
};
TrackVsFixes track_vs_fixes(std::span<const std::int64_t> t_ns, std::span<const Eigen::Vector3d> p_nb_n,
                            std::span<const PositionFix> fixes);

/// Ties the navigation frame n (origin at the start, x initial forward: docs/conventions.md) to the
/// frame of the fixes (local NED of the GNSS) without a magnetometer, causally:
///  1. while the fixes stay within still_radius_m of the first one (the walk has not started), they are
///     forwarded translated only (a rotation of a point near the origin moves it by less than the radius);
///  2. once they leave it, fixes are withheld and the navigator coasts; when the fixes have moved
///     baseline_m from the last forwarded one, the heading of n in the fix frame is the angle between the
///     fixes' displacement and the navigator's displacement over the same interval;
///  3. from then on every fix is forwarded turned into n (p_n = R' (p_ref - t)).
/// to_reference() maps navigated positions back for evaluation against the fixes.
struct FrameAlignConfig {
  double still_radius_m = 0.3;  ///< m
  double baseline_m = 4.0;      ///< m
};
class FrameAligner {
 public:
  explicit FrameAligner(const FrameAlignConfig& cfg = {}) : cfg_(cfg) {}
  /// f_ref: a fix in the fix frame (m); p_nav_n: the navigator's position at f_ref.t_ns (m, n). Returns
  /// the fix to give the navigator, in n, or nullopt while the heading is being determined.
  /// Horizontal sigmas are turned conservatively (both become max(sx, sy)).
  std::optional<PositionFix> push(const PositionFix& f_ref, const Eigen::Vector3d& p_nav_n);
  bool aligned() const { return aligned_; }
  /// Heading of n's x axis in the fix frame, rad, clockwise (0 until aligned).
  double heading_rad() const { return psi_; }
  /// p_ref = R_z(heading) p_n + t, m (identity rotation before alignment).
  Eigen::Vector3d to_reference(const Eigen::Vector3d& p_n) const;
  Eigen::Vector3d to_nav(const Eigen::Vector3d& p_ref) const;

 private:
  FrameAlignConfig cfg_;
  bool started_ = false, left_ = false, aligned_ = false;
  double psi_ = 0.0;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d first_ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_ref_ = Eigen::Vector3d::Zero(), anchor_nav_ = Eigen::Vector3d::Zero();
};

/// For dead-reckoning tracks that take no fixes (step-and-heading): each outage is flown from the
/// reference's position at its start, the track turned so that its course over the heading_window_s
/// before the start matches the reference's course over the same window (both from displacements,
/// data before the outage only); the error is the horizontal distance at the end, evaluated as in
/// outage_end_errors. An outage whose window displacement is below 0.5 m on either track is left out
/// (no course).
OutageReport reanchored_outage_errors(const OutageSchedule& s, std::span<const std::int64_t> t_ns,
                                      std::span<const Eigen::Vector3d> p_n, std::span<const PositionFix> reference,
                                      double heading_window_s = 3.0, double max_ref_gap_s = 0.3);

}  // namespace memsnav::nav::gnss
