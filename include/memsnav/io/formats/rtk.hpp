#pragma once
// The "rtkimu" format: the IMU logs of rtklibexplorer's GNSS_IMU walk (../shared/data/rtk-imu-walk/):
//   raw   FILE.csv      no header, 7 columns acc x y z (g), gyro x y z (deg/s), tick (ms since power-up);
//                       the first line is cut when it has fewer fields than the second (skipped), a last
//                       line without its end-of-line and fields (the log was cut) is dropped and counted
//                       (info extra "truncated_last_line"); a short line elsewhere is an InputError.
//                       With FILE.csv.tag (RTKLIB time-tag file) the ticks become GPS time (below).
//   _sf   FILE_sf.csv   the publisher's conversion, 11 columns: GPS time (s since 1970, GPST scale),
//                       acc x y z (g), gyro x y z (rad/s), 4 zero columns (not read).
// Spec "rtkimu:FILE" (raw or _sf told apart by the column count). Both are the csv reader with a channel
// map (io/channel_map.hpp): channels acc_*_g, gyro_*_dps (raw) or gyro_*_radps (_sf) in body FRD. The
// ICM45686 reads +1 g on z at rest (z up): FRD = (x, -y, -z) of the sensor, as the x-io NGIMU.
//
// Ticks -> GPS time with the .tag file: it records, at PC ticks after the file was opened, how many
// bytes of the log had been written, and the GPS time at opening. A sample's tick can only be older
// than its arrival, so offset = min over records of (arrival GPS time - tick of the last complete line
// written by then); t = tick + offset. The tag counts bytes of the log as written; when its last byte
// count equals the file size plus one byte per line, the log was written with CRLF line ends (the
// shared copy has LF) and the positions are corrected for it.
// Times are GPST ns since 1970 (the .pos fixes' clock, io/rtklib_pos.hpp); without a tag, tick ms.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "memsnav/core/source.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

/// An RTKLIB time-tag file (".tag" beside a logged stream).
struct RtkTimeTag {
  std::uint32_t tick_f = 0;          ///< PC tick at opening, ms
  std::int64_t t0_ns = 0;            ///< GPS time at opening, GPST ns since 1970
  struct Record {
    std::uint32_t tick_ms;           ///< PC ms after opening
    std::uint32_t fpos;              ///< bytes of the stream written by then
  };
  std::vector<Record> records;
};
/// Read a .tag file. InputError(file, 0, "", ...) when it is not "TIMETAG RTKLIB", is shorter than its
/// 76-byte header, or its record part is not whole (tick, fpos) pairs.
RtkTimeTag read_rtklib_tag(const std::filesystem::path& path);

/// Result of mapping a raw log's ticks to GPS time.
struct TickToGps {
  std::int64_t offset_ns = 0;     ///< t_gps = tick_ms * 1e6 + offset_ns
  std::int64_t latency_spread_ns = 0;  ///< max - min of the per-record offsets (delivery latency)
  std::size_t records_used = 0;
  bool crlf = false;              ///< the tag's byte positions were for CRLF line ends
};

/// "rtkimu:FILE" (see the file comment). InputError naming file/line/field on malformed content, and
/// naming the tag file when it does not match the log (byte counts beyond the file).
std::unique_ptr<Source> open_rtkimu(const std::filesystem::path& path, const SourceOptions& options);
/// The tick -> GPS mapping of a raw log and its tag (also used by open_rtkimu; exposed for tests and
/// reports). nullopt when no record names a complete line.
std::optional<TickToGps> rtk_tick_to_gps(const std::filesystem::path& log, const RtkTimeTag& tag);

}  // namespace memsnav::io
