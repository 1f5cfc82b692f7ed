#pragma once
// Analog sensor profiles: every datasheet figure the models need, as data (profiles/*.yaml), loaded by
// io::load_profile(). SI inside: volts, kelvin, ohms, farads, hertz, seconds; the measurand is m/s^2
// for accelerometers and rad/s for gyroscopes ("si" in a field name means "per unit of measurand").
// A NaN field means "not given by the datasheet"; models must then leave that error source off.
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace memsnav::sensor {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Where datasheets specify zero and sensitivity: 25 degC, in K.
inline constexpr double kDatasheetReferenceK = 298.15;
/// A figure the datasheet does not give (NaN) contributes nothing to an error model: 0, else v (same unit).
inline double or_zero(double v) { return std::isnan(v) ? 0.0 : v; }

/// A datasheet figure with its guaranteed limits (min/max) and typical value.
struct MinTypMax {
  double min = kNaN;
  double typ = kNaN;
  double max = kNaN;
  bool has_min() const { return !std::isnan(min); }
  bool has_typ() const { return !std::isnan(typ); }
  bool has_max() const { return !std::isnan(max); }
  /// typ when given, else the midpoint of min/max, else NaN.
  double nominal() const {
    if (has_typ()) return typ;
    if (has_min() && has_max()) return 0.5 * (min + max);
    return kNaN;
  }
  /// True when v lies within [min, max] (missing limits are open).
  bool within(double v) const { return (!has_min() || v >= min) && (!has_max() || v <= max); }
};

enum class SensorKind { accelerometer, gyroscope };

/// One self-test input (ADXL203 ST, ADXRS150 ST1/ST2): output change when the pin goes 0 -> 1.
struct SelfTest {
  std::string pin;      ///< "ST", "ST1", "ST2"
  MinTypMax response_V; ///< output change, V (signed: ST1 of the ADXRS150 is negative)
  double logic_high_min_V = kNaN; ///< lowest voltage read as logic 1, V
  double logic_low_max_V = kNaN;  ///< highest voltage read as logic 0, V
};

/// On-chip temperature sensor (ADXRS150 TEMP pin): V = V_at_ref + scale * (T - T_ref).
struct TemperatureSensor {
  double T_ref_K = 298.0;           ///< K
  double V_at_ref = 2.50;           ///< V at T_ref_K
  double scale_V_per_K = 0.0084;    ///< V/K, proportional to absolute temperature
};

struct AnalogSensorProfile {
  std::string name;                 ///< "ADXL203"
  std::string description;          ///< one line
  std::string datasheet;            ///< citation (document, revision, table)
  SensorKind kind = SensorKind::accelerometer;
  std::vector<std::string> axes;    ///< {"x","y"} (ADXL203) or {"z"} (yaw gyro)

  // Supply and ratiometry.
  MinTypMax supply_V;               ///< operating supply, V
  double supply_nominal_V = 5.0;    ///< supply at which sensitivity/zero are specified, V
  bool ratiometric = false;         ///< zero and sensitivity scale with Vs / supply_nominal_V (ADXL203)

  // Transfer function Vo = zero_V + sensitivity * input.
  MinTypMax sensitivity_V_per_si;   ///< V per (m/s^2) or V per (rad/s), at supply_nominal_V, 25 degC
  MinTypMax zero_V;                 ///< 0 g bias level / null, V at supply_nominal_V
  double range_si = kNaN;           ///< +- full-scale measurement range, m/s^2 or rad/s
  MinTypMax nonlinearity_frac_fs;   ///< best-fit-straight-line nonlinearity, fraction of full scale
  MinTypMax cross_axis_frac;        ///< cross-axis sensitivity, fraction
  double alignment_error_rad = kNaN;       ///< package alignment error, rad
  double axis_to_axis_alignment_rad = kNaN;///< X sensor to Y sensor, rad (multi-axis parts)

  // Noise.
  double noise_density_si_per_sqrt_hz = kNaN; ///< m/s^2/sqrt(Hz) or rad/s/sqrt(Hz), typ
  MinTypMax output_noise_V_rms;     ///< output noise, V rms (with the bandwidth stated in the datasheet)

  // Output filter: bandwidth = 1 / (2 pi R C).
  MinTypMax filter_R_ohm;           ///< internal filter resistor, ohm (ADXL203 32k, ADXRS150 R_OUT 180k)
  MinTypMax filter_C_F_range;       ///< allowed external capacitor, F
  double default_C_F = kNaN;        ///< capacitor fitted on the evaluation board, F

  // Temperature (delta from 25 degC).
  MinTypMax zero_tempco_V_per_K;    ///< zero/null drift, V/K (signed limits, e.g. -0.8 mg/K .. +0.8 mg/K)
  MinTypMax zero_drift_over_temp_V; ///< worst-case zero shift at T_min/T_max, V (ADXRS150: +-0.300 V)
  MinTypMax sensitivity_tempco_frac;///< sensitivity change ambient -> T_min/T_max, fraction
  double temp_min_K = kNaN;         ///< specified operating range, K
  double temp_max_K = kNaN;
  std::optional<TemperatureSensor> temperature_sensor;

  // Gyroscope-only effects (NaN for accelerometers).
  double g_sensitivity_si_per_mps2 = kNaN;   ///< linear acceleration effect, (rad/s) per (m/s^2)
  double sensitivity_supply_frac_per_V = kNaN; ///< sensitivity change per volt of supply, 1/V
  double null_supply_si_per_V = kNaN;        ///< null change per volt of supply, (rad/s)/V

  // Output stage.
  double swing_low_V = kNaN;        ///< lowest output voltage reachable, V
  double swing_high_V = kNaN;       ///< highest output voltage reachable at supply_nominal_V, V
  std::vector<SelfTest> self_tests;
  double turn_on_time_s = kNaN;
  double resonant_frequency_hz = kNaN;

  // Additional datasheet figures (added by the analog-chain loader; NaN/empty when not given).
  MinTypMax sensitivity_over_temp_V_per_si;  ///< guaranteed sensitivity limits over temperature, V/(si)
  MinTypMax sensitivity_per_supply_V_per_V_per_si; ///< ratiometric sensitivity per volt of supply, (V/V)/(si)
  MinTypMax zero_deviation_si;      ///< initial zero deviation from ideal, in measurand units (+- limits)
  double output_noise_bandwidth_hz = kNaN; ///< bandwidth over which output_noise_V_rms is stated, Hz
  MinTypMax swing_low_range_V;      ///< output swing low as tabulated (min/typ/max), V
  MinTypMax swing_high_range_V;     ///< output swing high as tabulated, V, at supply_nominal_V
  bool swing_high_tracks_supply = false; ///< swing high is "Vs - const" (ADXRS150) rather than fixed
  MinTypMax supply_current_A;       ///< quiescent supply current, A
  MinTypMax reference_V;            ///< on-chip reference output (ADXRS150 2.5 V pin), V
  MinTypMax bandwidth_range_hz;     ///< user-selectable bandwidth range from the datasheet, Hz
  /// Where figures come from, key -> text (e.g. "sensitivity_mV_per_dps" -> "report 5.1.2"); lets a
  /// profile mark figures assumed from a related part.
  std::vector<std::pair<std::string, std::string>> provenance;
  std::string source_file;          ///< file the profile was loaded from (empty when built in code)

  /// Bandwidth (Hz) set by capacitor C (F) with the typical R.
  double bandwidth_hz(double C_F) const;
  /// Capacitor (F) for a wanted bandwidth f (Hz): C = 1 / (2 pi R f) (report 6.2).
  double capacitor_for_bandwidth_F(double f_hz) const;
};

/// ADC front-end: N-bit converter with reference vref_V. counts -> volts as the report: c * vref/(2^N-1).
struct AdcConfig {
  int bits = 10;
  double vref_V = 5.0;
  int max_count() const { return (1 << bits) - 1; }
  double volts_per_count() const { return vref_V / static_cast<double>(max_count()); }
};

/// The whole analog front end of one unit: which sensors, which capacitors, which ADC, which channels.
struct TestBedConfig {
  std::string name;                 ///< "testbed-2007"
  std::string description;
  AnalogSensorProfile accelerometer;
  AnalogSensorProfile gyroscope;
  double accel_C_F = kNaN;          ///< fitted bandwidth capacitor on each accel axis, F
  double gyro_C_F = kNaN;           ///< fitted output capacitor on the gyro, F
  double supply_V = 5.0;            ///< supply voltage, V
  AdcConfig adc;
  double sample_interval_s = 0.165; ///< nominal sampling interval, s (report 6.6)
  int calibration_points = 50;      ///< samples averaged per channel for the bias (report 5.2.1)

  // Added by the analog-chain loader.
  std::string accelerometer_profile; ///< profile name the accelerometer was loaded from ("adxl203")
  std::string gyroscope_profile;     ///< profile name the gyroscope was loaded from ("adxrs150")
  double sample_interval_max_s = kNaN; ///< worst observed interval, s (report 6.6: 0.26 s)
  /// Channel names the test bed records (acc_x_counts, acc_y_counts, gyro_z_counts, ...).
  std::vector<std::string> channels;
  std::string source_file;           ///< file the configuration was loaded from
};

}  // namespace memsnav::sensor
