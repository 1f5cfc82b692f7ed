#pragma once
// The column/unit/axis mapping of a table whose header the project does not know (a user's own logger,
// the x-io NGIMU CSV, the rtk-imu-walk logs): which column is which IMU channel, in which unit, and with
// which sign, so that the channels arrive in body FRD (docs/conventions.md) at the io boundary.
//
// Text form (the CLI's and the config's), items separated by ',':
//     OUT=[-]COLUMN[:UNIT]
//   OUT     acc_x acc_y acc_z gyro_x gyro_y gyro_z mag_x mag_y mag_z temp t   (t = the time column)
//   COLUMN  a header name exactly as written ("Accelerometer X (g)"), or c0, c1, ... (0-based) for a
//           table without a header; a leading '-' flips the axis (sensor axis opposite to FRD's)
//   UNIT    any unit_from_string spelling (g, mps2, dps, deg/s, radps, uT, gauss, T, degC, s, ms ...);
//           omitted: the unit in the column's name ("(deg/s)", "_g"); neither: an error
//   e.g. "t=Time (s), acc_x=Accelerometer X (g), acc_y=-Accelerometer Y (g), gyro_z=-c6:dps"
// YAML form (channel_map_from_yaml): the text as one string, or a mapping OUT -> "[-]COLUMN[:UNIT]" or
// OUT -> {column: NAME, unit: UNIT, sign: 1 | -1}, optionally under a "channels:" key.
// Each mapped column becomes channel OUT_SUFFIX (acc_x_g, gyro_z_dps, mag_x_uT, temp_degC), the names
// nav::ImuConverter looks for; columns not in the map are not read.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "memsnav/core/sample.hpp"

namespace memsnav::io {

struct ChannelMapEntry {
  std::string channel;        ///< output stem: acc_x .. gyro_z, mag_x .. mag_z, temp, or t (time)
  std::string column;         ///< header name, or "cN" (0-based) for a table without header
  double sign = 1.0;          ///< +1, or -1 for "-COLUMN" (axis flipped)
  std::optional<Unit> unit;   ///< the ":UNIT" given; nullopt = from the column's name
};

struct ChannelMap {
  std::vector<ChannelMapEntry> entries;  ///< in the order given (the order of the output channels)
  /// Entry of an output stem ("acc_x", "t"), or nullptr.
  const ChannelMapEntry* find(std::string_view channel) const;
  /// Back to the text form (round-trips through parse_channel_map).
  std::string text() const;
};

/// Output stems a map accepts, comma separated (for messages).
std::string channel_map_outputs();

/// Parse the text form. Errors are InputError(where, 0, field, ...) with field the output stem of the
/// bad item ("acc_y"), or "channel_map" when the item has no '=': unknown output, output given twice,
/// empty column, unknown unit, a unit of the wrong quantity (acc: acceleration or counts/V/mV; gyro:
/// angular rate or counts/V/mV; mag: magnetic field; temp: temperature; t: time), a signed time.
ChannelMap parse_channel_map(std::string_view text, const std::string& where = "channel_map");

/// Parse the YAML form (a document: a string, or the mapping described above). Errors as
/// parse_channel_map, and for a YAML syntax error or a bad key in an entry ("colum") the field names
/// the key.
ChannelMap channel_map_from_yaml(const std::string& yaml, const std::string& where = "channel_map");

/// A map entry resolved against a header: the output channel and where its values come from.
struct MappedChannel {
  ChannelInfo info;        ///< output name (OUT_SUFFIX) and unit
  std::size_t column = 0;  ///< index in the header
  double sign = 1.0;
};
/// The map against a table's columns. InputError(file, line, OUT, ...) when a column is missing (the
/// message lists the columns) or no unit is known for it. The time entry, when present, is returned in
/// `time` (sign +1) and not among the channels.
struct ResolvedChannelMap {
  std::vector<MappedChannel> channels;
  std::optional<MappedChannel> time;
};
ResolvedChannelMap resolve_channel_map(const ChannelMap& map, const std::vector<std::string>& columns,
                                       const std::string& file, std::size_t header_line);

}  // namespace memsnav::io
