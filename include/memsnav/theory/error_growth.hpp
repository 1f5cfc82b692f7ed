#pragma once
// Closed-form growth of the free-integration error of the test bed (no threshold), from a profile.
// Pure functions, SI in and out (m, s, m/s^2, rad, rad/s; densities per sqrt(Hz)). Used beside the
// Monte Carlo (memsnav experiment) so that the simulator is validated by theory, see docs/experiments.md.
//
// Continuous-time textbook forms (white density N, constant bias b, time T):
//   position   sigma_p(T) = N * T^{3/2} / sqrt(3)      bias: p(T) = b * T^2 / 2
//   heading    sigma_h(T) = N * sqrt(T)                bias: h(T) = b * T
// What N is for the test bed: the datasheet "noise density" n is a ONE-SIDED amplitude spectral density
// (ADI: rms = n * sqrt(1.57 * f_c)). Through the one-pole RC filter (bandwidth f_c) and sampled every dt,
// the samples are a first-order autoregressive sequence with
//   sigma^2 = n^2 * (pi/2) * f_c,   rho = exp(-2 pi f_c dt)          (lag-one correlation)
// and the report's rectangle rule (sum of a_i * dt) gives, for T >> dt, a random walk with
//   N^2 = dt * sigma^2 * (1 + rho) / (1 - rho).
// In continuous time (dt -> 0) this tends to n^2 / 2 (N = n / sqrt(2): the two-sided density). For the
// ADXL203 at f_c = 1 Hz, dt = 0.165 s: rho = 0.355, N = 1.09 * n / sqrt(2) (sampling aliases 9 % more
// variance in); without the 1 Hz capacitors (f_c ~ 50 Hz) the samples are independent and
// N^2 = dt * n^2 * (pi/2) * f_c, 26 times n^2 / 2 (the "initial test" aliasing, report 6.2).
// ADC quantisation (step q, in SI) adds q^2/12 of white variance per sample, which is true only when the
// other noise dithers the converter (sigma >~ q / 2); with less noise the rounding is a fixed offset.
#include <cstddef>
#include <vector>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::theory {

/// One stationary noise component as sampled: variance sigma^2 and lag-one correlation rho (AR(1):
/// covariance sigma^2 * rho^|m| at a lag of m samples). rho = 0 is white.
struct NoiseComponent {
  double sigma_si = 0.0;  ///< standard deviation per sample, SI (m/s^2 or rad/s)
  double rho = 0.0;       ///< lag-one correlation, 0 <= rho < 1
};

/// Sampled one-pole RC-filtered white noise: density (one-sided, SI/sqrt(Hz)), RC bandwidth f_c (Hz),
/// sample interval dt (s). f_c = +inf (or <= 0) means "no filter": then the samples are independent
/// and sigma is infinite; use band_limited_white() for a sensor with its own bandwidth.
NoiseComponent rc_filtered(double density_si_per_sqrt_hz, double bandwidth_hz, double dt_s);

/// White samples of standard deviation sigma_si (SI).
NoiseComponent white(double sigma_si);

/// Gauss-Markov (first-order) bias of steady-state sigma (SI) and correlation time tau (s), sampled
/// every dt (s).
NoiseComponent gauss_markov(double sigma_si, double tau_s, double dt_s);

/// Quantisation as white noise: q / sqrt(12), q the ADC step in SI.
double quantisation_sigma(double step_si);

/// Random-walk coefficient of the rectangle-rule sum of a component sampled every dt:
/// N = sigma * sqrt(dt * (1 + rho) / (1 - rho)), SI * sqrt(s) (m/s/sqrt(s) or rad/sqrt(s)).
double random_walk_coefficient(const NoiseComponent& c, double dt_s);

/// Continuous forms. N in SI*sqrt(s), b in SI, T in s.
double position_sigma_white(double N, double T_s);   ///< N T^{3/2} / sqrt(3), m
double position_from_bias(double b, double T_s);      ///< b T^2 / 2, m
double heading_sigma_white(double N, double T_s);     ///< N sqrt(T), rad
double heading_from_bias(double b, double T_s);       ///< b T, rad

/// The legacy run's sample plan (report 5.2.1/5.3): gyro calibrated on `cal_points` samples, then the
/// accelerometers on the next `cal_points`, then `data_points` samples integrated (data_points - 1
/// intervals, each of length dt).
struct LegacyPlan {
  double dt_s = 0.165;           ///< sample interval, s
  std::size_t cal_points = 50;   ///< samples averaged per calibration phase; 0 = bias known exactly
  std::size_t data_points = 250; ///< samples integrated
};

/// Exact standard deviation of the legacy pipeline's position error along one accelerometer axis after
/// k intervals, k = 0 .. data_points - 1 (m), for the sum of independent components (SI: m/s^2),
/// including the error of the bias estimated from the accelerometer calibration window (which ends
/// right before the data). X_k = dt^2 * sum_{j<k} (k - j - 1/2) * (x_j - bhat).
std::vector<double> legacy_position_sigma(const std::vector<NoiseComponent>& noise, const LegacyPlan& plan);

/// Same for the heading (rad): G_k = dt * sum_{j<k} (r_j - bhat), gyro calibration window ends
/// cal_points samples before the data (the accelerometers are calibrated in between).
std::vector<double> legacy_heading_sigma(const std::vector<NoiseComponent>& noise, const LegacyPlan& plan);

/// Deterministic error of a constant residual bias b (SI) after k intervals: dt^2 k^2 / 2 * b (m) for
/// position (exact for the rectangle rule with the half-step term) and dt k b (rad) for heading.
std::vector<double> legacy_position_bias(double b, const LegacyPlan& plan);
std::vector<double> legacy_heading_bias(double b, const LegacyPlan& plan);

/// Noise description of the test bed's channels from its profile (datasheet figures, SI).
struct ChannelTheory {
  double density_si_per_sqrt_hz = 0.0;  ///< datasheet noise density, one-sided, SI/sqrt(Hz)
  double bandwidth_hz = 0.0;            ///< RC bandwidth 1/(2 pi R C), Hz
  double lsb_si = 0.0;                  ///< one ADC count in SI (volts per count / sensitivity)
  NoiseComponent sampled;               ///< rc_filtered(density, bandwidth, dt)
  double N_si_sqrt_s = 0.0;             ///< random_walk_coefficient(sampled, dt)
  double N_continuous_si_sqrt_s = 0.0;  ///< density / sqrt(2)
};
struct TestBedTheory {
  double dt_s = 0.165;
  ChannelTheory accel;  ///< m/s^2 (both axes identical in the datasheet)
  ChannelTheory gyro;   ///< rad/s
};
/// From a test-bed configuration (typical sensitivities, fitted capacitors, ADC, sample interval).
/// Throws std::invalid_argument when a needed figure is missing (NaN).
TestBedTheory theory_from_testbed(const sensor::TestBedConfig& tb);

}  // namespace memsnav::theory
