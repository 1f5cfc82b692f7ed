#pragma once
// The one sample type. A Frame is one time-stamped row of up to kMaxChannels channel values; what each
// value means (name and unit) is given once by the stream's Layout. Fixed-size storage: no allocation
// per sample, so streaming stays constant-memory and fast.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav {

inline constexpr std::size_t kMaxChannels = 16;

/// Physical unit of a channel. Names in files carry the unit as a suffix (acc_x_counts, gyro_z_dps).
enum class Unit {
  counts,  ///< raw ADC counts (integer valued)
  V,       ///< volts
  mV,      ///< millivolts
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
};

/// Suffix used in channel names for a unit ("counts", "V", "mV", "g", "mps2", "dps", "radps", "degC",
/// "K", "deg", "rad", "m", "" for unitless).
std::string_view unit_suffix(Unit u);
/// Parse the unit from a channel name's last '_'-separated token; nullopt when no known suffix.
std::optional<Unit> unit_from_channel_name(std::string_view name);

struct ChannelInfo {
  std::string name;  ///< e.g. "acc_x_counts"; the suffix must agree with unit
  Unit unit = Unit::unitless;
};

/// Names and units of the channels of a stream, in column order.
struct Layout {
  std::vector<ChannelInfo> channels;
  /// Index of the channel with this exact name, or nullopt.
  std::optional<std::size_t> find(std::string_view name) const;
  std::size_t size() const { return channels.size(); }
};

/// One time-stamped row. flags: bit i set when channel i was saturated/clipped at acquisition.
struct Frame {
  std::int64_t t_ns = 0;
  std::array<double, kMaxChannels> value{};
  std::uint32_t saturated = 0;
  bool is_saturated(std::size_t ch) const { return (saturated >> ch) & 1U; }
};

/// Metadata that travels with a recording: profile, rate, device, free key/value pairs.
struct RecordingInfo {
  std::string profile;         ///< sensor profile name, e.g. "adxl203+adxrs150" or "ADXL203"
  double rate_hz = 0.0;        ///< nominal sample rate, 0 when unknown
  std::string device;          ///< where it came from ("replay:<path>", "sim:<scenario>", ...)
  std::vector<std::pair<std::string, std::string>> extra;  ///< other '# key: value' lines
};

}  // namespace memsnav
