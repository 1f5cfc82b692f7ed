#pragma once
// Evaluation metrics of a navigated track (memsnav evaluate, memsnav navigate): pure functions on
// positions in the navigation frame n (docs/conventions.md: x initial forward, y initial right, z down),
// metres, times in ns. No I/O.
//
//   return-to-start error   |p_end - p_start| (3-D and horizontal), m, and as % of the distance travelled
//   2-D ARMSE (PyShoe)       both tracks moved to start at 0; the estimate rotated about z so that its
//                            position at the first point >= 0.8 m from its start points the way the
//                            reference does there; then mean over points of sqrt(((ex)^2 + (ey)^2) / 2)
//                            (the RMS over the two axes, as the publisher computes it)
//   heading drift            deg/min: heading change while still (the unit is at rest, so any change is
//                            drift), or the slope of the course error against a reference track
//   table statistics         mean, median and 95th percentile (linear between order statistics)
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace memsnav::nav {

/// Sum of |p[i+1] - p[i]| over the track, m (3-D). 0 for fewer than 2 points.
double distance_travelled_m(const std::vector<Eigen::Vector3d>& p_nb_n);
/// The same in the horizontal plane (x, y only), m.
double distance_travelled_xy_m(const std::vector<Eigen::Vector3d>& p_nb_n);

struct ReturnToStart {
  double error_m = 0.0;     ///< |p_end - p_start|, m
  double error_xy_m = 0.0;  ///< horizontal part, m
  double distance_m = 0.0;  ///< distance travelled (3-D), m
  /// error_m as a percentage of distance_m, %; nullopt when nothing was travelled.
  std::optional<double> percent_of_distance;
};
/// Return-to-start error of a track that should end where it started (a loop). Throws
/// std::invalid_argument for an empty track.
ReturnToStart return_to_start(const std::vector<Eigen::Vector3d>& p_nb_n);

/// The point at at_ns on the straight line through p0_nb_n (at t0_ns) and p1_nb_n (at t1_ns != t0_ns), m:
/// (1 - w) p0 + w p1 with w = (at_ns - t0_ns) / (t1_ns - t0_ns). The one two-point interpolation of
/// positions (interpolate_track, gnss::reference_at).
Eigen::Vector3d interpolate_between(std::int64_t t0_ns, const Eigen::Vector3d& p0_nb_n, std::int64_t t1_ns,
                                    const Eigen::Vector3d& p1_nb_n, std::int64_t at_ns);

/// Track position at at_ns by linear interpolation between the samples around it, m (t_ns increasing,
/// ns; at a sample's time that sample, the last one when times repeat). nullopt outside
/// [t_ns.front(), t_ns.back()] or for an empty track. Throws std::invalid_argument on size mismatch.
std::optional<Eigen::Vector3d> interpolate_track(std::span<const std::int64_t> t_ns,
                                                 std::span<const Eigen::Vector3d> p_nb_n, std::int64_t at_ns);

/// The estimate at the reference's times: interpolate_track of est_p (at est_t_ns, strictly
/// increasing) at each ref_t_ns inside [est_t_ns.front(), est_t_ns.back()]. `index` holds, per
/// returned point, the reference sample it belongs to. Throws std::invalid_argument on size mismatch.
struct PairedTracks {
  std::vector<Eigen::Vector3d> est;  ///< m
  std::vector<Eigen::Vector3d> ref;  ///< m
  std::vector<std::int64_t> t_ns;
  std::vector<std::size_t> index;  ///< into the reference
};
PairedTracks pair_tracks(const std::vector<std::int64_t>& est_t_ns, const std::vector<Eigen::Vector3d>& est_p,
                         const std::vector<std::int64_t>& ref_t_ns, const std::vector<Eigen::Vector3d>& ref_p);

struct Armse2d {
  double armse_m = 0.0;           ///< mean over points of sqrt(mean over x, y of (est - ref)^2), m
  double final_error_xy_m = 0.0;  ///< horizontal error at the last point after the alignment, m
  double rotation_rad = 0.0;      ///< rotation applied to the estimate about z (down), rad, clockwise positive
  std::size_t align_index = 0;    ///< point used for the rotation
  bool aligned = false;           ///< false: the estimate never got align_distance_m from its start (no rotation)
  std::size_t points = 0;
};
/// PyShoe's 2-D ARMSE of paired points (est[i] and ref[i] at the same time). Throws
/// std::invalid_argument when the sizes differ or there are no points.
Armse2d armse_2d(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                 double align_distance_m = 0.8);

/// Heading drift while still, deg/min: the sum of heading changes (wrapped to +-180 deg) between
/// consecutive samples that are both still, divided by the time spent between them. nullopt when the
/// track holds less than min_still_s of still time. yaw_deg clockwise positive; sizes must agree.
std::optional<double> still_heading_drift_deg_per_min(const std::vector<std::int64_t>& t_ns,
                                                      const std::vector<double>& yaw_deg,
                                                      const std::vector<bool>& still, double min_still_s = 1.0);

/// Course drift against a reference track, deg/min: least-squares slope over time of the angle (wrapped
/// to +-180 deg, then unwrapped) between est[i] - est[0] and ref[i] - ref[0] in the horizontal plane, at
/// the points where the reference is at least min_distance_m from its start (closer, the angle is
/// dominated by position noise). nullopt with fewer than 2 such points or no time span.
std::optional<double> course_drift_deg_per_min(const std::vector<std::int64_t>& t_ns,
                                               const std::vector<Eigen::Vector3d>& est,
                                               const std::vector<Eigen::Vector3d>& ref, double min_distance_m = 0.8);

struct Stats {
  std::size_t n = 0;
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;  ///< 95th percentile, linear between order statistics (position 0.95 (n - 1))
  double min = 0.0;
  double max = 0.0;
};
/// Statistics of a column (NaN values left out; n counts the rest). All zero with n = 0.
Stats table_stats(std::vector<double> values);
/// The q-quantile (0 <= q <= 1) of sorted values, linear between order statistics. Throws
/// std::invalid_argument when empty or q outside [0, 1].
double quantile_sorted(const std::vector<double>& sorted, double q);

}  // namespace memsnav::nav
