#include "memsnav/io/formats/rtk.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace {

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, "", "cannot open");
  std::string s;
  in.seekg(0, std::ios::end);
  s.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

std::size_t count_fields(std::string_view line) {
  line = trim(line);
  return line.empty() ? 0 : static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
}

// Where the lines of a raw log end, and whether its first and last lines are cut.
struct LogScan {
  std::string file;
  std::string text;
  std::vector<std::size_t> ends;  // offset just after each '\n'
  bool skip_first = false;        // the first line has fewer fields than the second
  std::size_t cut_last_line = 0;  // 1-based line of an unterminated short last line, 0 = none
  std::size_t fields = 0;         // fields of a complete line
};

LogScan scan_log(const std::filesystem::path& p) {
  LogScan s;
  s.file = p.string();
  s.text = read_all(p);
  for (std::size_t i = 0; i < s.text.size(); ++i)
    if (s.text[i] == '\n') s.ends.push_back(i + 1);
  const auto line_text = [&](std::size_t k) {  // 0-based line k
    const std::size_t b = k == 0 ? 0 : s.ends[k - 1];
    const std::size_t e = k < s.ends.size() ? s.ends[k] - 1 : s.text.size();
    return std::string_view(s.text).substr(b, e - b);
  };
  const std::size_t n_lines = s.ends.size() + (s.ends.empty() || s.ends.back() < s.text.size() ? 1 : 0);
  // Fields of a complete line: the most common count among the first lines (one cut line cannot decide).
  std::vector<std::size_t> counts;
  for (std::size_t k = 0; k < std::min<std::size_t>(n_lines, 9); ++k) counts.push_back(count_fields(line_text(k)));
  std::size_t best = 0;
  for (const std::size_t c : counts)
    if (std::count(counts.begin(), counts.end(), c) > std::count(counts.begin(), counts.end(), best)) best = c;
  s.fields = best;
  s.skip_first = n_lines >= 2 && counts[0] < s.fields;
  if (!s.ends.empty() && s.ends.back() < s.text.size() && n_lines >= 2 && count_fields(line_text(n_lines - 1)) < s.fields)
    s.cut_last_line = n_lines;
  return s;
}

// The logger's tick is a 32-bit millisecond counter (as the tag's): a tick outside it is not one, and
// would overflow the nanosecond arithmetic of the offset.
constexpr double kMaxTickMs = 4294967295.0;

// Tick (last field) of a complete 0-based line k, or nullopt when the field is not a number. InputError
// naming the line and the field for a number outside the counter's range.
std::optional<double> line_tick(const LogScan& s, std::size_t k) {
  const std::size_t b = k == 0 ? 0 : s.ends[k - 1];
  const std::string_view line = trim(std::string_view(s.text).substr(b, s.ends[k] - 1 - b));
  if (count_fields(line) != s.fields) return std::nullopt;
  const std::string last(line.substr(line.rfind(',') + 1));
  char* end = nullptr;
  const double v = std::strtod(last.c_str(), &end);
  if (end == last.c_str() || !std::isfinite(v)) return std::nullopt;
  if (!(v >= 0.0 && v <= kMaxTickMs))
    throw InputError(s.file, k + 1, "tick",
                     "tick " + shown_excerpt(last) + " ms is outside the logger's 32-bit millisecond counter "
                     "(0..4294967295): cannot be mapped to GPS time with the .tag file");
  return v;
}

std::optional<TickToGps> tick_to_gps(const LogScan& s, const RtkTimeTag& tag, const std::string& tag_file) {
  if (tag.records.empty()) return std::nullopt;
  const std::uint64_t last_pos = tag.records.back().fpos;
  TickToGps r;
  // Byte positions as written: LF as stored, or CRLF (one byte more per line) when that is what the
  // tag's last count says.
  if (last_pos == s.text.size() + s.ends.size() && !s.ends.empty() && s.text.find('\r') == std::string::npos)
    r.crlf = true;
  else if (last_pos > s.text.size())
    throw InputError(tag_file, 0, "",
                     "the tag counts " + std::to_string(last_pos) + " bytes but the log has " +
                         std::to_string(s.text.size()) + ": not this log's tag");
  std::vector<std::uint64_t> ends(s.ends.begin(), s.ends.end());
  if (r.crlf)
    for (std::size_t k = 0; k < ends.size(); ++k) ends[k] += k + 1;
  std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = std::numeric_limits<std::int64_t>::min();
  for (const auto& rec : tag.records) {
    // Last line complete by rec.fpos bytes.
    const auto it = std::upper_bound(ends.begin(), ends.end(), static_cast<std::uint64_t>(rec.fpos));
    if (it == ends.begin()) continue;
    const auto k = static_cast<std::size_t>(it - ends.begin()) - 1;
    if (k == 0 && s.skip_first) continue;
    const auto tick = line_tick(s, k);
    if (!tick) continue;
    const std::int64_t arrival = tag.t0_ns + static_cast<std::int64_t>(rec.tick_ms) * 1'000'000;
    const std::int64_t off = arrival - std::llround(*tick * 1e6);
    lo = std::min(lo, off);
    hi = std::max(hi, off);
    ++r.records_used;
  }
  if (r.records_used == 0) return std::nullopt;
  r.offset_ns = lo;
  r.latency_spread_ns = hi - lo;
  return r;
}

// The FRD channel map of the two layouts (ICM45686 z up: y and z negated).
ChannelMap rtk_map(bool sf) {
  return parse_channel_map(sf ? "t=c0:s, acc_x=c1:g, acc_y=-c2:g, acc_z=-c3:g, "
                                "gyro_x=c4:radps, gyro_y=-c5:radps, gyro_z=-c6:radps"
                              : "t=c6:ms, acc_x=c0:g, acc_y=-c1:g, acc_z=-c2:g, "
                                "gyro_x=c3:dps, gyro_y=-c4:dps, gyro_z=-c5:dps",
                           "rtkimu");
}

// The csv reader over the log, with the tick offset added to every time and a cut last line ended on.
class RtkImuSource : public Source {
 public:
  RtkImuSource(std::unique_ptr<CsvRecordingSource> inner, std::int64_t offset_ns, std::size_t cut_line)
      : inner_(std::move(inner)), offset_ns_(offset_ns), cut_line_(cut_line), info_(inner_->info()) {}
  const Layout& layout() const override { return inner_->layout(); }
  const RecordingInfo& info() const override { return info_; }
  RecordingInfo& mutable_info() { return info_; }
  bool next(Frame& out) override {
    try {
      if (!inner_->next(out)) return false;
    } catch (const InputError& e) {
      if (cut_line_ == 0 || e.line() != cut_line_) throw;
      return false;  // the logger's cut last line (counted in the info)
    }
    // A tick the tag did not map (the csv reader takes any time within int64 ns) can still overflow.
    if (__builtin_add_overflow(out.t_ns, offset_ns_, &out.t_ns))
      throw InputError(inner_->position().file, inner_->position_line(), "tick",
                       "time out of range once the GPS offset of the .tag file is added");
    return true;
  }
  SourceStats stats() const override { return inner_->stats(); }
  SourcePosition position() const override { return inner_->position(); }
  std::size_t position_line() const override { return inner_->position_line(); }
  const TimeAxisCheck* time_axis() const override { return inner_->time_axis(); }

 private:
  std::unique_ptr<CsvRecordingSource> inner_;
  std::int64_t offset_ns_;
  std::size_t cut_line_;
  RecordingInfo info_;
};

}  // namespace

RtkTimeTag read_rtklib_tag(const std::filesystem::path& path) {
  const std::string b = read_all(path);
  const std::string file = path.string();
  if (b.size() < 76 || b.rfind("TIMETAG RTKLIB", 0) != 0)
    throw InputError(file, 0, "", "not an RTKLIB time-tag file (expected 'TIMETAG RTKLIB' and a 76-byte header)");
  if ((b.size() - 76) % 8 != 0)
    throw InputError(file, 0, "", "record part is not whole (tick, fpos) pairs: a cut file?");
  RtkTimeTag t;
  std::uint32_t time_s = 0;
  double sec = 0.0;
  std::memcpy(&t.tick_f, b.data() + 60, 4);
  std::memcpy(&time_s, b.data() + 64, 4);
  std::memcpy(&sec, b.data() + 68, 8);
  if (!std::isfinite(sec) || sec < 0.0 || sec >= 1.0) throw InputError(file, 0, "", "bad start time fraction in the header");
  t.t0_ns = static_cast<std::int64_t>(time_s) * 1'000'000'000 + std::llround(sec * 1e9);
  const std::size_t n = (b.size() - 76) / 8;
  t.records.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(&t.records[i].tick_ms, b.data() + 76 + 8 * i, 4);
    std::memcpy(&t.records[i].fpos, b.data() + 80 + 8 * i, 4);
  }
  return t;
}

std::optional<TickToGps> rtk_tick_to_gps(const std::filesystem::path& log, const RtkTimeTag& tag) {
  return tick_to_gps(scan_log(log), tag, log.string() + ".tag");
}

std::unique_ptr<Source> open_rtkimu(const std::filesystem::path& path, const SourceOptions& options) {
  const std::string file = path.string();
  const LogScan scan = scan_log(path);
  const bool sf = scan.fields == 11;
  if (scan.fields != 7 && !sf)
    throw InputError(file, scan.skip_first ? 2 : 1, "",
                     "expected 7 columns (raw log: acc g, gyro deg/s, tick ms) or 11 (_sf: GPS time, acc g, "
                     "gyro rad/s, 4 zeros), found " + std::to_string(scan.fields));
  CsvRecordingOptions co;
  co.table = options;
  co.table.header = false;
  co.table.skip_rows = scan.skip_first ? 1 : 0;
  co.table.column_units.clear();
  co.table.channel_map = rtk_map(sf);
  std::int64_t offset = 0;
  std::optional<TickToGps> g;
  const std::filesystem::path tag_path = file + ".tag";
  std::error_code ec;
  if (!sf && std::filesystem::exists(tag_path, ec)) g = tick_to_gps(scan, read_rtklib_tag(tag_path), tag_path.string());
  if (g) offset = g->offset_ns;
  auto src = std::make_unique<RtkImuSource>(std::make_unique<CsvRecordingSource>(path, co), offset, scan.cut_last_line);
  RecordingInfo& info = src->mutable_info();
  info.device = "replay:rtkimu:" + file;
  info.extra.emplace_back("layout", sf ? "rtk-imu-walk _sf (publisher's conversion)" : "rtk-imu-walk raw log");
  if (scan.skip_first) info.extra.emplace_back("skipped_first_line", "1 (cut by the logger)");
  if (scan.cut_last_line) info.extra.emplace_back("truncated_last_line", std::to_string(scan.cut_last_line));
  if (g) {
    info.time_source = "tick (ms) + GPS offset from " + tag_path.filename().string();
    info.extra.emplace_back("tick_to_gps_offset_ns", std::to_string(g->offset_ns));
    info.extra.emplace_back("tag_latency_spread_ms", std::to_string(static_cast<double>(g->latency_spread_ns) * 1e-6));
    info.extra.emplace_back("tag_crlf", g->crlf ? "yes" : "no");
  } else if (!sf) {
    info.time_source = "tick (ms since power-up; no .tag file)";
  } else {
    info.time_source = "GPS time column (s since 1970, GPST)";
  }
  return src;
}

}  // namespace memsnav::io
