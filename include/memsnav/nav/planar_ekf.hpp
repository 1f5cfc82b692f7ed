#pragma once
// Planar error-state Kalman filter ("planar-ekf") for the report's hardware: a 2-axis accelerometer
// (ADXL203, body x/y) and a yaw gyro (ADXRS150, body z), axes kPlanarAxes, on a level board.
// Frames per docs/conventions.md: n = origin at the start, x initial forward, y initial right; heading
// psi clockwise positive; body x at psi points along (cos psi, sin psi) in n.
//
// Nominal state: p_nb_n (2, m), v_nb_n (2, m/s), psi_nb (rad), b_a (2, m/s^2, body), b_g (rad/s).
// Error state (order fixed, index constants below), error = true - estimate:
//   dp (2) | dv (2) | dpsi | dba (2) | dbg
// Continuous error dynamics (f = f_meas - b_a, a_n = R(psi) f, J a_n = (-a_n.y, a_n.x)):
//   dp' = dv,   dv' = J a_n dpsi - R dba - R n_a,   dpsi' = -dbg - n_g,   dba' = n_ba,   dbg' = n_bg
// with the white densities of NavConfig::noise (Kalibr names): n_a accelerometer_noise_density,
// n_g gyroscope_noise_density, n_ba accelerometer_random_walk, n_bg gyroscope_random_walk.
// Still periods (events still_start/still_end, recalibrate(), or the zero-velocity detector of
// nav/zero_velocity.hpp confirmed by the filter's own velocity, see PlanarEkfNavigator) apply a
// zero-velocity update, a zero-angular-rate update (the gyro reading is then a measurement of b_g and
// is not integrated: that is the heading hold, the true rate being zero) at every sample, so the
// biases are re-estimated at every stop (the report's hand recalibration every 50 points, 6.6) and,
// through the covariance, the position error accumulated since the last stop is corrected too.
// Pure: no I/O, no clock.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/zero_velocity.hpp"

namespace memsnav::nav::planar {

inline constexpr int kPos = 0;
inline constexpr int kVel = 2;
inline constexpr int kHead = 4;
inline constexpr int kAccBias = 5;
inline constexpr int kGyroBias = 7;
inline constexpr int kStates = 8;
/// Largest measurement dimension of an Update.
inline constexpr int kMaxMeas = 3;

using ErrorVector = Eigen::Matrix<double, kStates, 1>;
using ErrorCov = Eigen::Matrix<double, kStates, kStates>;

/// Nominal planar state with its error covariance (SI units squared, layout above).
struct State {
  std::int64_t t_ns = 0;
  Eigen::Vector2d p_nb_n = Eigen::Vector2d::Zero();  ///< m
  Eigen::Vector2d v_nb_n = Eigen::Vector2d::Zero();  ///< m/s
  double psi_nb = 0.0;                               ///< rad, clockwise positive
  Eigen::Vector2d b_a = Eigen::Vector2d::Zero();     ///< accelerometer bias, m/s^2, body x/y
  double b_g = 0.0;                                  ///< yaw gyro bias, rad/s
  ErrorCov P = ErrorCov::Zero();
};

/// Initial 1-sigma uncertainties (the calibration in force removed the bulk of the biases).
struct InitialSigma {
  double p_m = 1e-6;          ///< m
  double v_mps = 1e-3;        ///< m/s
  double psi_rad = 1e-6;      ///< rad
  double b_a_mps2 = 0.05;     ///< m/s^2
  double b_g_radps = 5e-3;    ///< rad/s
};
/// State at rest at the origin of `init` with the covariance of `sigma`.
State initial_state(const NavInit& init, const InitialSigma& sigma);

/// A linearised measurement of dimension m (1..kMaxMeas): residual r = z - h(x_est), Jacobian H with
/// respect to the error state, measurement noise covariance R (SI units squared).
struct Update {
  int m = 0;
  Eigen::Matrix<double, kMaxMeas, 1> r = Eigen::Matrix<double, kMaxMeas, 1>::Zero();
  Eigen::Matrix<double, kMaxMeas, kStates> H = Eigen::Matrix<double, kMaxMeas, kStates>::Zero();
  Eigen::Matrix<double, kMaxMeas, kMaxMeas> R = Eigen::Matrix<double, kMaxMeas, kMaxMeas>::Zero();
  std::string_view name;  ///< "zupt", "zaru" (static storage)
};

/// One propagation step over dt (s, > 0) with the body specific force f_ib_b (m/s^2, x/y, mean over
/// the step) and yaw rate w_z (rad/s, mean over the step), both as measured (biases not removed).
/// hold_heading: the unit is known not to rotate (still), so psi is not integrated and no gyro noise
/// enters. Covariance: Phi = I + F dt + (F dt)^2 / 2, Q by the trapezoid rule on Phi G Qc G' Phi'.
void propagate(State& x, const Eigen::Vector2d& f_ib_b, double w_z, double dt, const ImuNoise& noise,
               bool hold_heading);

/// Normalised innovation squared r' S^-1 r, S = H P H' + R. Throws std::invalid_argument for a
/// dimension out of 1..kMaxMeas or S not positive definite.
double nis(const State& x, const Update& u);
/// Kalman update in Joseph form (P = (I-KH) P (I-KH)' + K R K', symmetrised), error injected into the
/// nominal state. Returns the NIS. Throws as nis().
double apply_update(State& x, const Update& u);

/// Zero-velocity update: v_nb_n = 0 with sigma (m/s) per axis.
Update zupt(const State& x, double sigma_mps);
/// Zero-angular-rate update: the measured rate w_z (rad/s) is the bias, sigma (rad/s) covering the
/// residual rate and the gyro noise per sample.
Update zaru(const State& x, double w_z, double sigma_radps);

/// True when P is symmetric (relative 1e-9) and its Cholesky factorisation succeeds.
bool symmetric_positive_definite(const ErrorCov& P);

/// One ADC count of the front end in SI: accelerometer x (m/s^2) and gyro z (rad/s),
/// volts_per_count / sensitivity (the report's unit: 4.888 mV = 0.0479 m/s^2 and 0.391 deg/s).
struct AdcCount {
  double acc_mps2 = 0.0;
  double gyro_radps = 0.0;
};
AdcCount adc_count(const FrontEnd& front_end);

/// The stillness detector of the report's planar unit read by a quantising ADC, in physical units of
/// the front end: SHOE on acc x/y and gyro z over 3 samples (0.5 s at 6 Hz), the noise sigmas one ADC
/// count in SI (the datasheet noise behind the 1 Hz capacitors, about 0.14 mg and 0.06 deg/s, is far
/// below a count: a reading at rest moves by a count at most), threshold 2 (statistic units: the window's
/// squared deviations below two counts squared on average). Nothing in it depends on the motion.
DetectorConfig adc_planar_detector(const FrontEnd& front_end);

}  // namespace memsnav::nav::planar

namespace memsnav::nav {

/// The planar ESKF behind the Navigator seam. Samples with whole ADC counts (a quantising ADC): the
/// detector's sigmas, the white densities and the zero-angular-rate sigma are floored at one count of
/// NavConfig::front_end (planar::adc_count; a uniform error of one count for the densities and the
/// ZARU). Input: each axis is despiked (a sample that stands out of
/// the median of itself and its two neighbours by more than twice the detector's noise sigma is
/// replaced by that median; one sample of delay: state() is that of the previous sample). Stillness: between still_start and still_end, after
/// recalibrate() until the detector sees motion, or when the zero-velocity detector (NavConfig::detector
/// on the planar axes) says still AND the window mean of |f - b_a|^2 is below threshold * sigma_a^2 +
/// 9 tr(P_ba) (a level unit at rest feels no horizontal force beyond what its bias estimate may still
/// be wrong by; the 2-axis statistic cannot see a constant force)
/// AND the filter's own speed is below max(kSpeedGate_mps, 3 sigma): the accelerometers alone cannot
/// tell a stop from cruising at constant velocity (the report's 5.2.6 problem), the velocity estimate
/// can. A detected stop also ends when its zero-velocity innovation, or the zero-angular-rate innovation
/// of the sample's gyro reading, fails the kZuptGate test (motion or a turn the detector missed). Once the
/// caller has sent a still_start it owns the stillness: periods end at still_end only
/// and the detector no longer starts any.
class PlanarEkfNavigator final : public Navigator {
 public:
  /// sigma: initial uncertainties at reset() (defaults: the calibration in force removed the biases
  /// to within a few mg and 0.3 deg/s).
  explicit PlanarEkfNavigator(const NavConfig& config, const planar::InitialSigma& sigma = {});
  std::string_view name() const override { return "planar-ekf"; }
  AxisMask required_axes() const override { return kPlanarAxes; }
  void reset(const NavInit& init) override;
  void push(const ImuSample& s) override;
  NavState state() const override;
  NavState state_without_covariance() const override;
  void still_start(std::int64_t t_ns) override;
  void still_end(std::int64_t t_ns) override;
  /// Starts a still period now (the report's button): the filter re-estimates its biases itself.
  bool recalibrate() override;

  /// The filter state (nominal + covariance, planar layout).
  const planar::State& filter() const { return x_; }
  /// Updates applied since reset and the NIS of the last one.
  std::size_t updates() const { return updates_; }
  /// Still periods seen since reset (caller-signalled or detected).
  std::size_t still_periods() const { return still_periods_; }
  /// Speed below which a detector "still" is believed, m/s.
  static constexpr double kSpeedGate_mps = 0.05;
  /// NIS above which a detected stop's zero-velocity update is refused and the stop ends (chi-square,
  /// 2 degrees of freedom, 99.9 %); NavConfig::aiding.gate_chi2 overrides it when > 0.
  static constexpr double kZuptGate = 13.8;

 private:
  void begin_still(bool signalled);
  void end_still();
  void still_updates(const ImuSample& s);
  void process(const ImuSample& s);
  // The detector at the first interval dt (s): NavConfig::detector and ::noise, floored at one ADC
  // count (planar::adc_count) when the samples carry whole ADC counts (a quantising ADC); sets noise_
  // and zaru_sigma_.
  void start_detector(const ImuSample& s, double dt);
  double zaru_sigma_ = 0.0;  // rad/s: NavConfig::aiding.zaru_sigma_radps, floored as start_detector says
  // The innovation gate of detected stops (NavConfig::aiding.gate_chi2, else kZuptGate).
  double gate() const;

  NavConfig cfg_;
  ImuNoise noise_;  // the noise figures in force (cfg_.noise, floored as start_detector says)
  planar::InitialSigma sigma0_;
  planar::State x_;
  std::optional<ZeroVelocityDetector> det_;
  std::deque<ImuSample> raw_;  // the last samples, for the median-of-three despiking
  std::deque<double> f_win_;   // |f - b_a|^2 over the detector window, (m/s^2)^2
  bool caller_signals_ = false;  // a still_start was received: the caller owns the stillness
  std::optional<std::int64_t> pending_start_ns_, pending_end_ns_;
  bool still_ = false;
  bool signalled_ = false;   // inside a caller-signalled period (ends at still_end only)
  bool button_ = false;      // recalibrate(): still until the detector sees motion
  std::size_t samples_ = 0;  // processed (one behind pushed_ once the despiking window is full)
  std::size_t pushed_ = 0;
  std::size_t updates_ = 0;
  std::size_t still_periods_ = 0;
  Eigen::Vector2d f_prev_ = Eigen::Vector2d::Zero();
  double w_prev_ = 0.0;
};

}  // namespace memsnav::nav
