#pragma once
// The one reading path. Every command opens every recording with open_source(spec):
//   "csv:FILE"           the project's CSV recording, or any numeric table (CSV ',' ';' tab, whitespace,
//                        one number per line; plain or .xz): formats/csv.hpp
//   "legacy:DIR"         the report's folder (timing/accelx/accely/gyro.txt): formats/legacy.hpp
//   "imu_tk:ACC[,GYRO]"  imu_tk's whitespace .mat text pair (t, x, y, z counts): formats/imu_tk.hpp
//   "mpu6050:FILE"       the MPU6050 CSV of sunsided/sensor-fusion (sec, acc_*_g, gyro_*_dps, temp_C)
//   "pyshoe:FILE.mat"    a PyShoe MATLAB v5 trial (imu, ts; libmatio), body FRD: formats/pyshoe_mat.hpp
//   "xio:FILE"           the x-io NGIMU CSV ("Time (s),Gyroscope X (deg/s),..."), body FRD: formats/xio.hpp
//   "rtkimu:FILE"        rtk-imu-walk IMU logs (raw with its .tag -> GPS time, or _sf): formats/rtk.hpp
//   "sim:SCENARIO[,k=v]" the digital twin (formats/sim.hpp)
//   "iio:DEVICE[,k=v]"   a Linux IIO device through libiio, or a sysfs-laid-out tree (iio_source.hpp)
//   "i2c:BUS:ADDR[,k=v]" an ADS1115/ADS1015 on /dev/i2c-BUS (ads1x15.hpp)
//   "serial:PORT[,k=v]"  a microcontroller streaming the serial line protocol (formats/serial.hpp)
//   "rundb:FILE.db"      a run of the run store (SQLite; io/run_store.hpp, docs/run-store.md)
//   "replay:SPEC"        any of these, delivered in real time at its own time stamps (paced_source.hpp)
//   bare path            an existing folder -> legacy; a .mat holding imu and ts -> pyshoe; a file with
//                        the SQLite header -> rundb; a file with the MPU6050 header -> mpu6050, the
//                        NGIMU header -> xio; any other file -> csv
//   "SCHEME:REST"        any scheme added with register_source_scheme()
// The built-in schemes are registered by register_builtin_sources() (called by open_source and
// source_schemes on first use), so library users and unit tests need no static registrars.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/channel_map.hpp"

namespace memsnav::io {

/// Settings a source may use; each source ignores what it does not need.
struct SourceOptions {
  std::uint64_t seed = 1;                 ///< seed for sources that draw random numbers (simulator)
  int adc_bits = 10;                      ///< ADC resolution for counts range checks of recordings
                                          ///< and legacy folders, bits (a file's "# adc_bits:" must agree);
                                          ///< 0 = unknown for tables (the caller checks counts itself)
  std::string testbed = "testbed-2007";   ///< test-bed profile name or path (profiles/)
  std::size_t frames_hint = 0;            ///< frames the caller expects to consume (0 = unknown); a
                                          ///< generated source may use it as its length
  double rate_hz = 0.0;                   ///< wanted sample rate for generated sources, Hz (0 = default)

  // --- tables (csv, mpu6050) ---
  /// Sample rate of a table without a time column, Hz (or with time_column = "none": times are
  /// index / table_rate_hz). Also accepted: the file's "# rate_hz:" line.
  std::optional<double> table_rate_hz;
  /// Time column: "" = the first of kTimeColumns present; "none" = ignore any time column and use
  /// table_rate_hz; else that column's name (its unit from its name, seconds by default).
  std::string time_column;
  /// Units of columns whose names carry none: "gyro_x=dps,acc_x=g" (unit_from_string spellings), or
  /// "*=g" for every channel without a unit. Overrides a unit parsed from the name.
  std::string column_units;
  /// ADC bits of the counts columns of a table that is not a project recording and has no
  /// "# adc_bits:" line (nullopt: counts are only checked to be integers, not range-checked).
  std::optional<int> table_adc_bits;
  /// Lines to skip at the very start of a table (a logger's truncated first line).
  std::size_t skip_rows = 0;
  /// Header line: nullopt = detect (a line with a non-number is a header), true / false to force.
  std::optional<bool> header;
  /// Time-axis policy (duplicates, gap threshold) of every file source.
  TimeAxisOptions time;
  /// Duplicated timestamps as the user asked for them (--time-policy): when set, open_source puts it in
  /// time.duplicates for every source, and a format's own default (the x-io NGIMU nudges when nothing
  /// was asked) does not apply. Unset: time.duplicates, with the format's default.
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  /// The caller splits the record at the time gaps of time_axis() (allan, psd). Under the
  /// time policy rate a gap then anchors the rebuilt times anew; otherwise it is refused
  /// (io/retimed_source.hpp). The policy rate takes its rate from table_rate_hz when set.
  bool splits_time_gaps = false;
  /// Column/unit/axis mapping of a table (io/channel_map.hpp: parse_channel_map, channel_map_from_yaml).
  /// Given: the csv source reads only the mapped columns, as channels OUT_UNIT with the signs applied,
  /// and takes the time from the map's t entry (else as without a map). column_units is then ignored.
  std::optional<ChannelMap> channel_map;
  /// Refuse a recording whose "# profile:" names no profile that resolve_profile_path() finds
  /// (InputError naming the file and the line).
  bool check_profile = true;
};

/// Makes a source from the part of the spec after "scheme:".
using SourceFactoryFn = std::function<std::unique_ptr<Source>(const std::string& rest, const SourceOptions&)>;

/// Register the built-in schemes (csv, legacy, imu_tk, mpu6050, pyshoe, xio, sim, ...). Idempotent and thread-safe.
void register_builtin_sources();

/// Add (or replace) a scheme. Scheme names: [a-z0-9_-]+, at least 2 characters (so that "C:" style
/// drive letters are never taken for schemes). Throws std::invalid_argument on a bad name or empty fn.
void register_source_scheme(std::string scheme, SourceFactoryFn fn);
/// Registered scheme names, sorted.
std::vector<std::string> source_schemes();

/// Open a source from a spec (see the file comment). Under the time policy rate (time_policy or
/// time.duplicates) the source comes wrapped in an io::RetimedSource (io/retimed_source.hpp): file
/// sources are opened twice when no rate is given (once to estimate it); "replay:" retimes its inner
/// source, then paces it. Throws InputError naming the spec when the scheme
/// is unknown or the path does not exist, and whatever the source's constructor throws (InputError
/// with file, line and field for bad content).
std::unique_ptr<Source> open_source(const std::string& spec, const SourceOptions& options = {});

}  // namespace memsnav::io
