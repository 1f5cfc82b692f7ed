#pragma once
// The navigator seam: every navigation method (the report's legacy pipeline, the planar strapdown,
// later filters with zero-velocity updates, step-and-heading) implements Navigator and is made by name,
// so `memsnav run --method`, `memsnav process --method` and `memsnav experiment --method` all offer
// every method at once. Pure: no I/O, no clock.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/imu_sample.hpp"

namespace memsnav::nav {

/// Navigation state, frames per docs/conventions.md: n = origin at the start, x initial forward,
/// y initial right, z down; b = body FRD.
struct NavState {
  std::int64_t t_ns = 0;                              ///< time of the last sample, ns
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();   ///< position, m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();   ///< velocity, m/s (legacy: body-axis velocity, see below)
  double psi_nb = 0.0;                                ///< heading, rad, clockwise positive seen from above
  std::optional<Eigen::Quaterniond> q_nb;             ///< 3-D attitude (navigators that estimate it)
  std::optional<Eigen::MatrixXd> P;                   ///< error covariance (filters), layout of the navigator
  bool still = false;                                 ///< inside a still period
  std::size_t samples = 0;                            ///< samples pushed since reset
  /// Zero-velocity detector output for the last sample (nav/zero_velocity.hpp), dimensionless, in
  /// navigators that run a detector: the statistic T and the threshold it was compared with.
  std::optional<double> zv_statistic;
  std::optional<double> zv_threshold;
};

/// Initial state and the calibration in force at reset.
struct NavInit {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();  ///< m/s
  double psi_nb = 0.0;                               ///< rad, clockwise positive
  ImuCalibration calibration;                        ///< what the samples were corrected with
};

/// Sensor noise figures, Kalibr imu.yaml names and units (what `memsnav allan --imu-yaml` writes).
/// Continuous-time densities; a filter at rate f uses sigma_discrete = density * sqrt(f).
struct ImuNoise {
  double accelerometer_noise_density = 1.0e-3;  ///< m/s^2/sqrt(Hz) (velocity random walk)
  double accelerometer_random_walk = 1.0e-4;    ///< m/s^3/sqrt(Hz) (bias instability as a random walk)
  double gyroscope_noise_density = 1.0e-4;      ///< rad/s/sqrt(Hz) (angle random walk)
  double gyroscope_random_walk = 1.0e-6;        ///< rad/s^2/sqrt(Hz)
};

/// Zero-velocity (stance) detection, nav/zero_velocity.hpp. Thresholds are in each statistic's own
/// dimensionless units (SHOE: the GLRT statistic of Skog et al. 2010 normalised by the noise sigmas).
struct DetectorConfig {
  std::string kind = "adaptive";    ///< shoe | ared (angular-rate energy) | amv (acc moving variance) |
                                    ///< mag (acc magnitude) | adaptive
  std::size_t window = 5;           ///< samples in the test window
  double threshold = 0.0;           ///< 0 = the kind's documented default
  double sigma_a_mps2 = 0.0;        ///< acc noise per sample for the statistic, m/s^2; 0 = from ImuNoise
                                    ///< (ins, zupt-ins: 0 = 0.01, the foot-mounted default, docs/nav_ins.md)
  double sigma_w_radps = 0.0;       ///< gyro noise per sample for the statistic, rad/s; 0 = from ImuNoise
                                    ///< (ins, zupt-ins: 0 = 1.745e-3 = 0.1 deg/s)
  double min_still_s = 0.0;         ///< a stance shorter than this is ignored, s
  double hysteresis = 1.0;          ///< leave a stance only when T > threshold * hysteresis (>= 1)
  double adaptive_horizon_s = 1.2;  ///< adaptive: span of the running min/max of log10 T, s (about a gait cycle)
  double threshold_floor = 0.0;     ///< adaptive: lowest threshold (T units); 0 = documented default
  double threshold_ceiling = 0.0;   ///< adaptive: highest threshold (T units); 0 = documented default
};

/// Measurement noise of the aiding updates (nav/aiding.hpp) and the still-period updates.
struct AidingConfig {
  double zupt_sigma_mps = 0.01;          ///< zero-velocity update, m/s per axis
  double zaru_sigma_radps = 1.0e-3;      ///< zero-angular-rate update, rad/s per axis
  double foot_zaru_sigma_radps = 0.1;    ///< the same for a foot-mounted unit (ins, zupt-ins): a foot rolls in stance
  double heading_hold_sigma_rad = 1.0e-3;///< heading hold while still, rad
  double mag_sigma_rad = 0.05;           ///< magnetometer heading, rad
  double mag_norm_tolerance = 0.15;      ///< field norm gate: |m| within this fraction of the reference
  double mag_dip_tolerance_rad = 0.1;    ///< dip-angle gate, rad
  double gate_chi2 = 0.0;                ///< innovation gate (chi-square, per update); 0 = off
  /// Heading uncertainty opened at the first position fix when the heading is not tied to north (no
  /// magnetometer): the fixes' frame then defines n, and the filter finds its heading in it once the
  /// unit moves (aiding::open_heading), rad.
  double fix_heading_sigma_rad = 1.0;
};

/// Handling of clipped samples (nav/saturation.hpp): what a clipped reading may hide, and for how long
/// after a shock no still decision is taken.
struct SaturationConfig {
  double acc_excess_sigma_mps2 = 30.0;    ///< 1-sigma of the unseen part of a clipped acc axis, m/s^2 (~3 g)
  double gyro_excess_sigma_radps = 5.0;   ///< same for a clipped gyro axis, rad/s (~290 deg/s)
  double hold_off_s = 0.05;               ///< no ZUPT/ZARU within this time after a clipped sample, s
  double max_clipped_fraction = 0.5;      ///< a record with more clipped samples than this is bad input
};

/// Step-and-heading (--method pdr).
struct PdrConfig {
  double weinberg_k = 0.48;      ///< step length = k * (a_max - a_min)^(1/4), m / (m/s^2)^(1/4)
  double min_step_s = 0.25;      ///< shortest step interval, s
  double peak_mps2 = 1.0;        ///< minimum peak of |f| - g that counts as a step, m/s^2
};

/// Configuration shared by the navigators (each reads what it needs). Loaded from YAML by
/// io/nav_config.hpp (`memsnav navigate --config`); every field has a documented default.
struct NavConfig {
  FrontEnd front_end;            ///< ADC and sensitivities (legacy redoes the report's counts arithmetic)
  double threshold_mps2 = 0.0;   ///< legacy: |a| below this is zeroed, m/s^2 (report 5.2.4: 0.15); 0 = off
  double gravity_mps2 = 9.80665; ///< local gravity magnitude, m/s^2
  double rate_hz = 0.0;          ///< nominal sample rate, Hz; 0 = from the timestamps
  double align_s = 0.5;          ///< still time at the start used for roll/pitch (and bias) alignment, s
  /// Initial gyro bias of the 3-D filters: "window" = the alignment window's mean rate, "zero" = 0 (the
  /// factory calibration), "auto" = the method's default (ins: window; zupt-ins: zero, because a person
  /// standing sways: on the PyShoe trials the window mean reached 0.04 rad/s, far above the bias of the
  /// factory-calibrated IMUs, docs/nav_ins.md).
  std::string align_gyro_bias = "auto";
  /// 1-sigma of that initial gyro bias, rad/s; 0 = the method's default (ins: 1e-3 after the window
  /// mean; zupt-ins: 1e-4, a calibrated MEMS IMU's turn-on bias).
  double gyro_bias_sigma_radps = 0.0;
  /// "none", or "rts": a recorded file is navigated forward and then smoothed backward (fixed-interval
  /// Rauch-Tung-Striebel, nav/rts_smoother.hpp) by the navigators that can (ins, zupt-ins;
  /// Navigator::smooths). Offline only: the track is known when the recording has ended.
  std::string smoother = "none";
  ImuNoise noise;
  /// Least process noise of the 3-D filters (per entry: max(noise, process_floor)): a foot's unmodelled
  /// dynamics (heel strike, vibration, the linearisation over a fast swing) dwarf a MEMS part's own
  /// figures. Default: 0.5 m/s^2 and 0.5 deg/s per sample at 200 Hz as densities (docs/nav_ins.md).
  ImuNoise process_floor{0.035, 0.0, 6.2e-4, 0.0};
  DetectorConfig detector;
  AidingConfig aiding;
  PdrConfig pdr;
  SaturationConfig saturation;
};

/// An external position fix (GNSS, a surveyed landmark): position in n with its 1-sigma per axis.
struct PositionFix {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();   ///< m
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Ones();  ///< m, 1-sigma per axis
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  ///< fix antenna relative to the IMU, body, m
  /// Antenna velocity in n (GNSS Doppler velocity, RTKLIB vn/ve/vu turned into n), m/s, when the source
  /// gives one, with its 1-sigma per axis (aiding::velocity_fix_update).
  std::optional<Eigen::Vector3d> v_nb_n;
  Eigen::Vector3d v_sigma_mps = Eigen::Vector3d::Constant(0.1);
};

class Navigator {
 public:
  virtual ~Navigator() = default;
  /// Name in the factory ("legacy", "planar").
  virtual std::string_view name() const = 0;
  /// Axes the method needs, and whether it needs them as ADC counts/volts (legacy).
  virtual AxisMask required_axes() const = 0;
  virtual bool needs_counts() const { return false; }

  /// Start over from `init` (position, velocity, heading, calibration in force).
  virtual void reset(const NavInit& init) = 0;
  /// One sample; times must strictly increase (std::invalid_argument otherwise).
  virtual void push(const ImuSample& s) = 0;
  /// State after the samples pushed so far.
  virtual NavState state() const = 0;
  /// The same without the covariance (NavState::P empty): what a per-sample consumer such as a track
  /// needs, without copying a filter's covariance to the heap at every sample. Filters override it
  /// (their state() is this plus P); the default drops P from state().
  virtual NavState state_without_covariance() const {
    NavState s = state();
    s.P.reset();
    return s;
  }
  /// Heading in degrees, clockwise positive. Navigators that integrate in degrees (legacy) return their
  /// own value, so reports stay bit-identical to the report's arithmetic.
  virtual double heading_deg() const;

  /// Events. A still period starts/ends (the unit is known to be at rest between them).
  virtual void still_start(std::int64_t /*t_ns*/) {}
  virtual void still_end(std::int64_t /*t_ns*/) {}
  /// "Recalibrate now" (the report's suggested button). Returns true when the navigator re-estimates
  /// its biases itself; false when the caller must run a calibration and reset() with the new one
  /// (legacy and planar: the run's gyro-then-accelerometer calibration, report 5.3).
  virtual bool recalibrate() { return false; }
  /// An external position fix at f.t_ns (no later than the last sample pushed). Returns false when the
  /// navigator does not use fixes.
  virtual bool fix(const PositionFix& /*f*/) { return false; }
  /// Steps counted since reset (step-and-heading navigators); nullopt for navigators that do not
  /// detect steps (so that `navigate --json` can print "steps" for every method).
  virtual std::optional<std::size_t> steps() const { return std::nullopt; }
  /// True when the navigator keeps what a fixed-interval smoother needs (NavConfig::smoother "rts" in
  /// a navigator that supports it).
  virtual bool smooths() const { return false; }
  /// The smoothed states since the end of the navigator's start-up (alignment), one per sample after it
  /// in time order (t_ns, p_nb_n, v_nb_n, psi_nb, q_nb; no P, still and detector fields as the last
  /// state()); empty unless smooths(). Every sample pushed so far is used.
  virtual std::vector<NavState> smoothed_track() const { return {}; }
};

/// A navigator by name; nullptr when the name is unknown (see navigator_names()).
std::unique_ptr<Navigator> make_navigator(std::string_view name, const NavConfig& config);

struct NavigatorInfo {
  std::string name;
  std::string description;  ///< one line
};
/// Every registered navigator, in the order shown to users.
const std::vector<NavigatorInfo>& navigators();
std::vector<std::string> navigator_names();
/// "legacy, planar": for error messages.
std::string navigator_list();

}  // namespace memsnav::nav
