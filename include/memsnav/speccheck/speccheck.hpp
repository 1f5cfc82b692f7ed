#pragma once
// Datasheet compliance (pure): measured values with a confidence against a profile's min/typ/max,
// each judged by a stated rule into PASS / FAIL / INFO. Inputs are already-measured voltages (from
// recordings, or transcribed from the 2007 report's Tables 9-14); display units are the datasheet's
// (V, mV, mV/g, mV/(deg/s), ug/sqrt(Hz), deg/s/sqrt(Hz), mg/degC, mV/degC).
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::speccheck {

inline constexpr double kNaN = sensor::kNaN;

enum class Verdict { pass, fail, info };
std::string to_string(Verdict v);  ///< "PASS", "FAIL", "INFO"

/// One line of the compliance table.
struct CheckLine {
  std::string test;          ///< "zero-g bias", "sensitivity (6.7.3 per point)", ...
  std::string device;        ///< "accelerometer 1", "gyroscope"
  std::string axis;          ///< "X", "Y", "Z", "ST1", ...
  std::string condition;     ///< "+1 g", "-2 deg/s", "" when none
  double measured = kNaN;    ///< in `unit`
  double confidence = kNaN;  ///< +- half-width (95 %) in `unit`; NaN = not known (transcribed readings)
  std::string unit;          ///< display unit
  sensor::MinTypMax limits;  ///< datasheet limits in `unit` (NaN where the datasheet gives none)
  std::string rule;          ///< how the verdict was reached, in words
  Verdict verdict = Verdict::info;
  std::string source;        ///< where the measurement comes from ("report Table 11", a file name)
  std::string note;          ///< extra facts (orientation, sample range, marginal confidence)
};

/// PASS when value lies in [min, max] (missing limits open, tol absorbs decimal round-off of
/// transcribed readings), FAIL otherwise; INFO when neither min nor max is given. Limits may be
/// given in either order (signed self-test limits).
Verdict judge_within(double value, const sensor::MinTypMax& limits, double tol = 1e-9);
/// True when the interval value +- confidence reaches outside [min, max] (a marginal PASS/FAIL).
bool straddles(double value, double confidence, const sensor::MinTypMax& limits);

// ---- Measurements (volts, SI temperatures) ----

/// Mean of a still 0 g recording of one accelerometer axis.
struct ZeroGMeasurement {
  std::string device, axis;
  double mean_V = kNaN, conf_V = kNaN;  ///< mean output and 95 % half-width, V
  double min_V = kNaN, max_V = kNaN;    ///< sample extremes, V (for the note)
  std::size_t samples = 0;
  std::string source;
};

/// One accelerometer axis held at -1 g, 0 g and +1 g (report 6.7.3 / 5.2.1).
struct OneGMeasurement {
  std::string device, axis;
  double minus_g_V = kNaN, zero_g_V = kNaN, plus_g_V = kNaN;  ///< V
  double minus_conf_V = kNaN, zero_conf_V = kNaN, plus_conf_V = kNaN;  ///< 95 % half-widths, V
  /// +1 for an axis whose output rises at "+1 g", -1 when mounted the other way round (the report's
  /// accelerometer 1 X). 0 = take it from sign(V+g - V-g) and say so.
  int orientation = 0;
  std::string source;
};

/// Gyroscope output with no rotation (6.7.4).
struct GyroNullMeasurement {
  std::string device;
  double null_V = kNaN, conf_V = kNaN;
  std::string source;
};

/// Gyroscope output at a known rate next to its null (Table 13). Rate in deg/s, clockwise positive.
struct GyroRateMeasurement {
  std::string device;
  double null_V = kNaN, null_conf_V = kNaN;
  double rate_V = kNaN, rate_conf_V = kNaN;
  double rate_dps = kNaN;
  std::string source;
};

/// Output with a self-test pin low and high (Table 14).
struct SelfTestMeasurement {
  std::string device, axis;   ///< axis: the output read ("Z", "X", "Y")
  std::string pin;            ///< "ST1", "ST2", "ST"
  sensor::SensorKind kind = sensor::SensorKind::gyroscope;
  double low_V = kNaN, high_V = kNaN;
  double low_conf_V = kNaN, high_conf_V = kNaN;
  std::string source;
};

/// Noise density measured from a still recording, SI (m/s^2/sqrt(Hz) or rad/s/sqrt(Hz)).
struct NoiseMeasurement {
  std::string device, axis;
  sensor::SensorKind kind = sensor::SensorKind::accelerometer;
  double density_si = kNaN, conf_si = kNaN;
  double f1_hz = kNaN, f2_hz = kNaN;
  std::string note;           ///< filter correction applied, quantisation floor, ...
  std::string source;
};

/// Slope of the output against temperature from a temperature-swept still recording, V/K.
struct TempcoMeasurement {
  std::string device, axis;
  sensor::SensorKind kind = sensor::SensorKind::accelerometer;
  double slope_V_per_K = kNaN, conf_V_per_K = kNaN;
  double T_lo_K = kNaN, T_hi_K = kNaN;  ///< temperature span covered, K
  std::string source;
};

struct SpecMeasurements {
  double supply_V = 5.0;  ///< supply during the tests, V (ratiometric limits are scaled to it)
  std::string title;
  std::vector<ZeroGMeasurement> zero_g;
  std::vector<OneGMeasurement> one_g;
  std::vector<GyroNullMeasurement> gyro_null;
  std::vector<GyroRateMeasurement> gyro_rate;
  std::vector<SelfTestMeasurement> self_test;
  std::vector<NoiseMeasurement> noise;
  std::vector<TempcoMeasurement> tempco;
};

/// Evaluate every measurement against the profiles (either may be null when the measurements hold no
/// line for that kind; a line whose profile is missing throws std::invalid_argument).
std::vector<CheckLine> evaluate(const SpecMeasurements& m, const sensor::AnalogSensorProfile* accel,
                                const sensor::AnalogSensorProfile* gyro);

/// Counts of each verdict.
struct Summary {
  std::size_t pass = 0, fail = 0, info = 0;
};
Summary summarize(const std::vector<CheckLine>& lines);

// ---- Statistics used by the recording front end ----

/// Mean with a 95 % half-width 1.96 * s / sqrt(n_eff), n_eff = n (1 - rho1) / (1 + rho1) from the
/// lag-1 autocorrelation rho1 (clamped to [0, 0.99]): a filtered, oversampled record has fewer
/// independent samples than rows. Units: those of x.
struct MeanEstimate {
  double mean = kNaN, half_width_95 = kNaN, stddev = kNaN, min = kNaN, max = kNaN;
  double n_eff = 0.0;
  std::size_t n = 0;
};
MeanEstimate mean_estimate(std::span<const double> x);

/// Ordinary least squares y = a + b x; half_width_95 = 1.96 * standard error of b.
struct LineFit {
  double intercept = kNaN, slope = kNaN, slope_half_width_95 = kNaN;
  std::size_t n = 0;
};
LineFit fit_line(std::span<const double> x, std::span<const double> y);

}  // namespace memsnav::speccheck
