#pragma once
// The one sample type and the one unit parser. A Frame is one time-stamped row of up to kMaxChannels
// channel values; what each value means (name and unit) is given once by the stream's Layout.
// Fixed-size storage: no allocation per sample, so streaming stays constant-memory and fast.
// Every reader (recordings, tables, spectra, Allan, calibration) takes channel units from
// unit_from_channel_name / unit_from_string and their meaning from unit_info: nothing else parses units.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace memsnav {

// 32: the widest tables read (mpu6050-set2 sensor-stats.csv, 21 columns); Frame::saturated is 32 bits.
inline constexpr std::size_t kMaxChannels = 32;

/// Physical unit of a channel. Names in files carry the unit as a suffix (acc_x_counts, gyro_z_dps) or
/// in parentheses ("Gyroscope X (deg/s)").
enum class Unit {
  counts,  ///< raw ADC counts (integer valued); needs a profile/calibration to become SI
  V,       ///< volts (sensor output voltage; needs a profile to become the measured quantity)
  mV,      ///< millivolts (as V)
  g,       ///< standard gravities (9.80665 m/s^2)
  mps2,    ///< m/s^2
  dps,     ///< degrees per second
  radps,   ///< rad/s
  degC,    ///< degrees Celsius
  K,       ///< kelvin
  deg,     ///< degrees (angle)
  rad,     ///< radians (angle)
  m,       ///< metres
  unitless,
  mg,      ///< milli-g (1e-3 x 9.80665 m/s^2)
  ug,      ///< micro-g (1e-6 x 9.80665 m/s^2)
  uT,      ///< microtesla
  gauss,   ///< gauss (1e-4 T)
  s,       ///< seconds
  ms,      ///< milliseconds
  us,      ///< microseconds
  ns,      ///< nanoseconds
  Pa,      ///< pascal
  hPa,     ///< hectopascal (= mbar)
  T,       ///< tesla
};

/// What a unit measures.
enum class Quantity {
  acceleration,
  angular_rate,
  magnetic_field,
  temperature,
  voltage,
  angle,
  length,
  time,
  pressure,
  counts,
  unknown,
};

/// Everything the readers need to know about a unit.
struct UnitInfo {
  Unit unit = Unit::unitless;
  Quantity quantity = Quantity::unknown;
  std::string_view suffix;    ///< canonical name suffix ("dps"); "" for unitless
  std::string_view label;     ///< human label ("deg/s", "m/s^2", "counts")
  Unit si_unit = Unit::unitless;  ///< the SI unit of the quantity (radps, mps2, K, T, rad, m, s, Pa)
  std::string_view si_label;  ///< label of the SI unit ("rad/s", "m/s^2", "K", "T", "V", "s", "Pa")
  /// SI value = factor * value + offset (degC -> K: factor 1, offset 273.15; uT -> T: factor 1e-6).
  double si_factor = 1.0;
  double si_offset = 0.0;
  /// True when factor/offset give SI from the unit alone. False for counts, V and mV (the sensor's
  /// profile and calibration are needed: that conversion is the SI IMU-sample stage's job) and unitless.
  bool physical = false;
  /// Largest magnitude a sample in this unit can plausibly have, in this unit: 1e5 rad/s for angular
  /// rates, 1e6 m/s^2 (1e5 g) for accelerations, 2^32 for counts, 1e4 V for voltages, 1e100 otherwise
  /// (keeps squared sums of any length finite). Readers refuse a larger finite value (1e308 from a
  /// corrupt line) with a file:line:field error instead of letting the estimators turn it into inf.
  double max_abs = 1e100;
};

/// Canonical suffix used in channel names for a unit ("counts", "V", "mV", "g", "mg", "ug", "mps2",
/// "dps", "radps", "degC", "K", "deg", "rad", "m", "uT", "T", "gauss", "s", "ms", "us", "ns", "Pa", "hPa";
/// "" for unitless).
std::string_view unit_suffix(Unit u);
/// Full description of a unit.
UnitInfo unit_info(Unit u);
/// Name of a quantity ("acceleration", "angular_rate", ...), for JSON and messages.
std::string_view quantity_name(Quantity q);

/// Unit of a channel from its name: the last '_'-separated token ("acc_x_g", "temp_C" -> degC,
/// "gyro_x_rad_s" -> radps), or a unit in parentheses at the end ("Gyroscope X (deg/s)" -> dps,
/// "Time (s)" -> s). nullopt when no known unit. Case-sensitive for suffixes (m vs M, g vs G).
std::optional<Unit> unit_from_channel_name(std::string_view name);
/// Unit from a bare unit string: a suffix ("dps", "mps2", "C") or a label ("deg/s", "m/s^2", "m/s2",
/// "rad/s", "degC", "°C"). nullopt when unknown. Used for user column/unit mappings ("gyro_x=dps").
std::optional<Unit> unit_from_string(std::string_view unit);
/// Every accepted suffix/unit spelling, space separated, for error messages.
std::string accepted_unit_suffixes();

/// Physical quantity a channel measures: from its unit when that is physical, else from its name
/// ("acc*" -> acceleration, "gyro*" -> angular_rate, "mag*" -> magnetic_field, "*temp*" ->
/// temperature), else voltage for V/mV, counts for counts, unknown otherwise.
Quantity channel_quantity(std::string_view name, Unit unit);

struct ChannelInfo {
  std::string name;  ///< e.g. "acc_x_counts"; the suffix must agree with unit (when it has one)
  Unit unit = Unit::unitless;
};

/// Names and units of the channels of a stream, in column order.
struct Layout {
  std::vector<ChannelInfo> channels;
  /// Index of the channel with this exact name, or nullopt.
  std::optional<std::size_t> find(std::string_view name) const;
  std::size_t size() const { return channels.size(); }
};

/// One time-stamped row. saturated: bit i set when channel i was saturated/clipped at acquisition.
/// seq: sequence number filled by the source (0 for the first frame, +1 per frame; a device source
/// copies its hardware counter so that jumps show lost frames).
struct Frame {
  std::int64_t t_ns = 0;
  std::array<double, kMaxChannels> value{};
  std::uint32_t saturated = 0;
  std::uint64_t seq = 0;
  bool is_saturated(std::size_t ch) const { return (saturated >> ch) & 1U; }
};

/// Metadata that travels with a recording: profile, rate, device, free key/value pairs.
struct RecordingInfo {
  std::string profile;         ///< sensor profile name, e.g. "testbed-2007"
  double rate_hz = 0.0;        ///< nominal sample rate, Hz; 0 when unknown
  std::string device;          ///< where it came from ("replay:<path>", "sim:<scenario>", ...)
  std::vector<std::pair<std::string, std::string>> extra;  ///< other '# key: value' lines
  std::string file;            ///< file the metadata came from ("" for generated sources)
  std::size_t profile_line = 0;  ///< 1-based line of "# profile:" in `file`, 0 when none
  /// How sample times were obtained: "column t_s", "rate 100 Hz given", "rate_hz 6.06 of the file", ...
  std::string time_source;
};

}  // namespace memsnav
