#pragma once
// Sensor error models of the simulated test bed, each one switchable, and the per-unit parameters
// drawn from a datasheet profile (sensor::TestBedConfig). Figures the datasheets give (noise density,
// zero/sensitivity limits, tempcos, cross-axis, g-sensitivity, ...) come from the profile; figures
// they do not give (bias instability, bias random walk, supply ripple, spikes, timing, tilt) are
// assumptions in ErrorParams, documented in docs/simulator.md with their reasons.
#include <cstdint>
#include <string>
#include <vector>

#include "memsnav/sensor/profile.hpp"
#include "memsnav/sim/rng.hpp"

namespace memsnav::sim {

/// One switch per error source. Off = the effect is absent (its parameter takes its ideal value).
struct ErrorSwitches {
  bool white_noise = false;        ///< white noise of the datasheet density (band-limited by the RC filter)
  bool output_filter = false;      ///< first-order RC output filter (signal lag; noise correlated/aliased).
                                   ///< Off: no signal lag and independent noise samples of the same variance
  bool unit_bias = false;          ///< per-unit zero (0 g bias / null) drawn within datasheet min/max
  bool unit_sensitivity = false;   ///< per-unit sensitivity drawn within datasheet min/max
  bool bias_instability = false;   ///< first-order Gauss-Markov bias (assumed parameters)
  bool random_walk = false;        ///< bias random walk (rate/acceleration random walk, assumed)
  bool nonlinearity = false;       ///< cubic best-fit-straight-line deviation up to the datasheet figure
  bool cross_axis = false;         ///< cross-axis sensitivity and in-plane misalignment (datasheet)
  bool supply_ripple = false;      ///< supply ripple acting ratiometrically (ADXL203) / via supply coeffs (gyro)
  bool temperature = false;        ///< ambient profile + warm-up through the datasheet tempcos
  bool gyro_g_sensitivity = false; ///< gyro linear-acceleration sensitivity (datasheet, per-unit direction)
  bool board_tilt = false;         ///< board tilt: gravity leaks into the horizontal accelerometer axes
  bool adc_quantisation = false;   ///< rounding to integer counts (off: counts are real-valued)
  bool adc_clipping = false;       ///< ADC range [0, 2^N-1] and sensor output swing limits
  bool timing_jitter = false;      ///< sample interval jitter (report 6.6: up to about 1 ms)
  bool timing_gaps = false;        ///< occasional long intervals (report 6.6: 0.26 s)
  bool noise_spikes = false;       ///< rare large samples (report Figure 41)

  /// Every source on.
  static ErrorSwitches all_on();
  /// Every source off: the simulator then returns the exact noiseless counts of the ideal analog chain
  /// (nominal zero and sensitivity, no filter, no quantisation).
  static ErrorSwitches none();
  /// The effects the report's final test bed showed (6.2-6.6): all_on() without supply ripple (the
  /// report used a regulated bench supply) and without nonlinearity (motions are far below full scale).
  static ErrorSwitches report_2007();

  /// Switch names in declaration order ("white_noise", "output_filter", ...).
  static const std::vector<std::string>& names();
  /// Set the switch `name`; returns false when the name is unknown.
  bool set(const std::string& name, bool on);
  /// Value of switch `name`; throws std::invalid_argument when unknown.
  bool get(const std::string& name) const;
  bool operator==(const ErrorSwitches&) const = default;
};

/// Sample timing (report 6.6: mean interval 0.165 s, jitter up to about 1 ms, occasional 0.26 s).
struct TimingModel {
  double mean_interval_s = 0.165;  ///< mean of the regular intervals, s
  double jitter_max_s = 0.001;     ///< jitter: uniform in [-jitter_max_s, +jitter_max_s], s
  double gap_interval_s = 0.26;    ///< length of an occasional long interval, s
  double gap_probability = 0.01;   ///< probability that an interval is a long one (assumed)
};

/// Ambient temperature and warm-up: T(t) = T_ambient0 + ramp * t + warmup * (1 - exp(-t / tau)).
struct TemperatureModel {
  double ambient_K = 296.15;          ///< ambient at t = 0, K (23 degC, a lab)
  double ambient_ramp_K_per_s = 0.0;  ///< slow ambient drift, K/s
  double warmup_rise_K = 3.0;         ///< self-heating rise of the die after power-up, K (assumed)
  double warmup_tau_s = 300.0;        ///< its time constant, s (assumed)
  /// Die temperature at t_s (s), K.
  double at(double t_s) const;
};

/// Parameters the datasheets do not give (assumed, see docs/simulator.md). Per-sensor values are in
/// volts at the sensor output so they are independent of the sensitivity draw.
struct ErrorParams {
  // Bias instability: first-order Gauss-Markov, steady-state sigma and correlation time. Chosen so that
  // successive 50-point accelerometer biases differ by about 2.5 mV (mean |jump|) and a 50-point bias
  // deviates from the whole-set average by about 2.3 mV, as in report 6.6 ("approximately 3 mV",
  // 2.93 mV in Figure 42), and the gyro's 50-point bias error is about 0.07 deg/s (Table 5 mean drift).
  double accel_bias_instability_V = 0.004;  ///< V (sigma), about 4 mg at 1000 mV/g
  double gyro_bias_instability_V = 0.0015;  ///< V (sigma), about 0.12 deg/s at 12.5 mV/deg/s
  double bias_correlation_s = 10.0;         ///< s
  // Bias random walk: sigma of the bias change after 1 s.
  double accel_random_walk_V_per_sqrt_s = 5e-5;  ///< V/sqrt(s)
  double gyro_random_walk_V_per_sqrt_s = 1e-4;   ///< V/sqrt(s)
  // Supply ripple: sinusoid plus white supply noise.
  double ripple_amplitude_V = 0.010;  ///< peak, V
  double ripple_frequency_hz = 60.0;  ///< Hz (mains through the bench supply)
  double supply_noise_V = 0.002;      ///< white supply noise per sample, V rms
  bool adc_ratiometric = true;        ///< ADC reference = supply (microcontroller ADC on Vcc)
  // Noise spikes (Figure 41: about 2 of 250 Y samples exceed 0.15 m/s^2).
  double spike_probability = 0.008;   ///< per sample and channel
  double accel_spike_min_mps2 = 0.15; ///< spike magnitude uniform in [min, max], m/s^2
  double accel_spike_max_mps2 = 0.40;
  double gyro_spike_min_radps = 0.01; ///< rad/s
  double gyro_spike_max_radps = 0.03;
  // Board tilt drawn per unit: roll and pitch uniform in [-max, max].
  double tilt_max_rad = 0.01;         ///< rad (about 0.6 deg: a board on a bench, assumed)
  // Gyro TEMP pin noise (the datasheet gives none).
  double temp_pin_noise_V = 0.001;    ///< V rms per sample
  TemperatureModel temperature{};
  /// Signal sub-steps of the RC filter between samples (first-order-hold exact within a sub-step);
  /// 1 is exact for inputs linear between samples, more resolves vibration. >= 1.
  int filter_substeps = 1;
};

/// Per-unit parameters of one analog channel (volts at the sensor output, nominal supply, 25 degC).
struct ChannelDraw {
  double zero_V = 0.0;               ///< V
  double sensitivity_V_per_si = 0.0; ///< V per m/s^2 or V per rad/s
  double zero_tempco_V_per_K = 0.0;  ///< V/K from 25 degC
  double sensitivity_tempco_per_K = 0.0;  ///< fractional change per K from 25 degC, 1/K
  double nonlinearity_frac_fs = 0.0; ///< signed peak BFSL deviation, fraction of full scale
  double range_si = 0.0;             ///< full scale used by the nonlinearity shape, m/s^2 or rad/s
};

/// Everything drawn for one unit (physical board) from the profile and the switches.
struct UnitDraw {
  ChannelDraw acc_x, acc_y, gyro;
  double cross_xy_frac = 0.0;      ///< acc_x senses cross_xy_frac * f_y
  double cross_yx_frac = 0.0;      ///< acc_y senses cross_yx_frac * f_x
  double misalign_rad = 0.0;       ///< in-plane rotation of the accelerometer axes, rad
  double axis_to_axis_rad = 0.0;   ///< non-orthogonality of acc_y relative to acc_x, rad
  double gyro_g_sens_si = 0.0;     ///< (rad/s) per (m/s^2) magnitude
  double gyro_g_dir[3] = {0.0, 0.0, 0.0};  ///< unit direction in b of the sensed acceleration
  double tilt_roll_rad = 0.0;      ///< board tilt, rad
  double tilt_pitch_rad = 0.0;
};

/// Draw a unit. Values within the datasheet's min/max are truncated normals around the typical value
/// (sigma = (max - min) / 6); a switch that is off leaves the nominal value (or 0 for error terms).
/// Uses only `eng`; callers derive it with make_engine(seed, stream) so each unit is independent.
UnitDraw draw_unit(const sensor::TestBedConfig& cfg, const ErrorSwitches& sw, const ErrorParams& par,
                   Engine& eng);

/// Nominal (ideal) unit: typical zero and sensitivity, no errors.
UnitDraw nominal_unit(const sensor::TestBedConfig& cfg);

/// Standard deviation (V) of the sampled output noise of a channel: density (si/sqrt(Hz)) *
/// sensitivity (V/si) * sqrt(pi/2 * f_c) with f_c (Hz) the RC bandwidth.
double output_noise_sigma_V(double density_si_per_sqrt_hz, double sensitivity_V_per_si, double f_c_hz);

}  // namespace memsnav::sim
