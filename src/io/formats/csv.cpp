#include "memsnav/io/formats/csv.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/line_reader.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::io {

namespace {
std::string fmt_s(std::int64_t t_ns) {
  char buf[40];
  return std::string(buf, format_seconds(t_ns, buf));
}
std::string fmt_d(double v) {
  char buf[40];
  return std::string(buf, format_double(v, buf));
}

TableOptions table_options(const SourceOptions& o) {
  TableOptions t;
  t.delimiter = 0;
  t.header = o.header;
  t.skip_lines = o.skip_rows;
  return t;
}

// Line of the "# key:" metadata line, by a second look at the first lines (the table keeps no lines).
std::size_t metadata_line(const std::string& file, std::string_view key) {
  LineReader r(file);
  std::string_view line;
  while (r.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (t.front() != '#') break;
    const std::string_view body = trim(t.substr(1));
    const auto colon = body.find(':');
    if (colon != std::string_view::npos && trim(body.substr(0, colon)) == key) return r.line_number();
  }
  return 0;
}

// "gyro_x=dps,acc_x=g" or "*=g".
std::vector<std::pair<std::string, Unit>> parse_column_units(const std::string& spec, const std::string& file) {
  std::vector<std::pair<std::string, Unit>> out;
  std::size_t start = 0;
  while (start < spec.size()) {
    std::size_t end = spec.find(',', start);
    if (end == std::string::npos) end = spec.size();
    const std::string_view item = trim(std::string_view(spec).substr(start, end - start));
    start = end + 1;
    if (item.empty()) continue;
    const auto eq = item.rfind('=');
    if (eq == std::string_view::npos)
      throw InputError(file, 0, "column_units", "expected COLUMN=UNIT, got '" + std::string(item) + "'");
    const std::string col(trim(item.substr(0, eq)));
    const auto u = unit_from_string(item.substr(eq + 1));
    if (!u)
      throw InputError(file, 0, "column_units",
                       "unknown unit '" + std::string(trim(item.substr(eq + 1))) + "' for column '" + col +
                           "' (units: " + accepted_unit_suffixes() + ")");
    out.emplace_back(col, *u);
  }
  return out;
}

const char* const kBom = "\xEF\xBB\xBF";
}  // namespace

CsvRecordingSource::CsvRecordingSource(const std::filesystem::path& path, CsvRecordingOptions options)
    : table_(path, table_options(options.table)),
      bits_(options.adc_bits),
      recording_bits_(options.recording_adc_bits),
      time_(path.string(), "t_s", options.table.time) {
  read_metadata(options.table);
  read_header(options.table);
}

void CsvRecordingSource::read_metadata(const SourceOptions& o) {
  const std::string& file = table_.file();
  info_.file = file;
  std::optional<int> file_bits;
  for (const auto& [key, value] : table_.metadata()) {
    if (key == "memsnav-recording") {
      recording_ = true;
      const long long v = parse_integer(value, file, 0, "memsnav-recording");
      if (v != kRecordingFormatVersion)
        throw InputError(file, 0, "memsnav-recording",
                         "format version " + value + " is not supported (this build reads version " +
                             std::to_string(kRecordingFormatVersion) + ")");
    } else if (key == "profile") {
      info_.profile = value;
    } else if (key == "rate_hz") {
      info_.rate_hz = parse_double(value, file, 0, "rate_hz");
      if (info_.rate_hz <= 0) throw InputError(file, 0, "rate_hz", "must be > 0, got " + value);
    } else if (key == "device") {
      info_.device = value;
    } else {
      if (key == "adc_bits") {
        const long long b = parse_integer(value, file, 0, "adc_bits");
        if (b < 1 || b > 31) throw InputError(file, 0, "adc_bits", "must be 1..31, got " + value);
        file_bits = static_cast<int>(b);
      }
      info_.extra.emplace_back(key, value);
    }
  }
  // Counts are range-checked only against bits known for this file: its "# adc_bits:" line, or the
  // bits given by the caller (CsvRecordingOptions::adc_bits), or the test bed's bits for the project's
  // recordings. Otherwise a generic table's counts (any logger's ADC) are only checked to be integers.
  if (recording_ && !bits_) bits_ = recording_bits_;
  if (file_bits) {
    if (bits_ && *bits_ != *file_bits)
      throw InputError(file, 0, "adc_bits",
                       "the file says " + std::to_string(*file_bits) + " bits but the test bed has " +
                           std::to_string(*bits_));
    bits_ = file_bits;
  }
  if (info_.device.empty()) info_.device = "replay:" + file;
  if (!info_.profile.empty()) {
    info_.profile_line = metadata_line(file, "profile");
    if (o.check_profile && info_.profile != o.testbed) {
      try {
        (void)resolve_profile_path(info_.profile);
      } catch (const InputError&) {
        std::string known;
        for (const auto& p : list_profiles()) known += (known.empty() ? "" : ", ") + p;
        throw InputError(file, info_.profile_line, "profile",
                         "unknown profile '" + info_.profile + "' (profiles: " + known + ")");
      }
    }
  }
}

void CsvRecordingSource::read_header(const SourceOptions& o) {
  const std::string& file = table_.file();
  const std::size_t header_line = table_.has_header() ? table_.line_number() : 0;
  std::vector<std::string> cols = table_.columns();
  if (!cols.empty() && cols[0].rfind(kBom, 0) == 0) cols[0] = cols[0].substr(3);  // UTF-8 byte-order mark
  for (std::size_t i = 0; i < cols.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (cols[j] == cols[i]) throw InputError(file, header_line, cols[i], "duplicate column");
  if (o.channel_map) {
    read_mapped_header(o, cols, header_line);
    return;
  }
  // Time column: a recording's is t_s; a table's any of kTimeColumns, the one asked for, or none.
  if (recording_) {
    t_col_ = find_time_column(cols, "t_s");
  } else if (o.time_column == "none") {
    t_col_.reset();
  } else if (!o.time_column.empty()) {
    t_col_ = find_time_column(cols, o.time_column);
    if (!t_col_) (void)table_.require_column(o.time_column);  // InputError listing the columns
  } else {
    t_col_ = find_time_column(cols);
  }
  const auto mapping = parse_column_units(o.column_units, file);
  if (t_col_)
    for (const auto& [col, u] : mapping)
      if (col == t_col_->name && unit_info(u).quantity == Quantity::time) t_col_->ns_per_unit = unit_info(u).si_factor * 1e9;
  if (t_col_) {
    time_ = TimeAxisCheck(file, t_col_->name, o.time);
    info_.time_source = "column " + t_col_->name;
  } else if (recording_) {
    // Refused after the channel names are checked (a misnamed time column is a channel without unit).
  } else {
    time_from_rate(o, header_line);
  }
  for (const auto& [col, unit] : mapping)
    if (col != "*" && std::find(cols.begin(), cols.end(), col) == cols.end()) (void)table_.require_column(col);
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (t_col_ && i == t_col_->index) continue;
    const std::string& name = cols[i];
    std::optional<Unit> unit = unit_from_channel_name(name);
    for (const auto& [col, u] : mapping)
      if (col == name || (col == "*" && !unit)) unit = u;
    if (!unit) {
      if (recording_)
        throw InputError(file, header_line, name,
                         "channel name has no unit suffix (expected e.g. acc_x_counts, gyro_z_dps, supply_V; "
                         "suffixes: " + accepted_unit_suffixes() + ")");
      unit = Unit::unitless;
    }
    layout_.channels.push_back(ChannelInfo{name, *unit});
    ch_col_.push_back(i);
    max_abs_.push_back(unit_info(*unit).max_abs);
  }
  if (recording_ && !t_col_) throw InputError(file, header_line, "t_s", "no t_s column (time in seconds) in the header");
  if (layout_.channels.empty())
    throw InputError(file, header_line, "",
                     "no channel columns besides " + (t_col_ ? t_col_->name : std::string("the time")));
  if (layout_.channels.size() > kMaxChannels)
    throw InputError(file, header_line, "",
                     std::to_string(layout_.channels.size()) + " channels, at most " + std::to_string(kMaxChannels));
}

// Only the columns of SourceOptions::channel_map, as OUT_UNIT channels with their signs.
void CsvRecordingSource::read_mapped_header(const SourceOptions& o, const std::vector<std::string>& cols,
                                            std::size_t header_line) {
  const std::string& file = table_.file();
  const ResolvedChannelMap r = resolve_channel_map(*o.channel_map, cols, file, header_line);
  if (r.time) {
    t_col_ = TimeColumn{r.time->column, cols[r.time->column], unit_info(r.time->info.unit).si_factor * 1e9};
  } else if (o.time_column == "none") {
    t_col_.reset();
  } else if (!o.time_column.empty()) {
    t_col_ = find_time_column(cols, o.time_column);
    if (!t_col_) (void)table_.require_column(o.time_column);
  } else {
    t_col_ = find_time_column(cols);
  }
  if (t_col_) {
    time_ = TimeAxisCheck(file, t_col_->name, o.time);
    info_.time_source = "column " + t_col_->name;
  } else {
    time_from_rate(o, header_line);
  }
  for (const auto& m : r.channels) {
    if (t_col_ && m.column == t_col_->index)
      throw InputError(file, header_line, m.info.name, "column '" + cols[m.column] + "' is the time column");
    if (m.info.unit == Unit::counts && m.sign < 0)
      throw InputError(file, header_line, m.info.name, "counts cannot be negated (their zero is not 0): map V or a physical unit");
    layout_.channels.push_back(m.info);
    ch_col_.push_back(m.column);
    max_abs_.push_back(unit_info(m.info.unit).max_abs);
    sign_.push_back(m.sign);
  }
  info_.extra.emplace_back("channel_map", o.channel_map->text());
}

// Times from a rate: SourceOptions::table_rate_hz, else the file's '# rate_hz:' line.
void CsvRecordingSource::time_from_rate(const SourceOptions& o, std::size_t header_line) {
  const std::string& file = table_.file();
  double rate = 0.0;
  if (o.table_rate_hz) {
    rate = *o.table_rate_hz;
    if (!(rate > 0.0) || !std::isfinite(rate)) throw InputError(file, 0, "rate_hz", "sample rate must be > 0 Hz");
    info_.time_source = "rate " + fmt_d(rate) + " Hz given";
    if (info_.rate_hz <= 0) info_.rate_hz = rate;
  } else if (info_.rate_hz > 0) {
    rate = info_.rate_hz;
    info_.time_source = "rate " + fmt_d(rate) + " Hz of the file's '# rate_hz:' line";
  } else {
    throw InputError(file, header_line, "t_s",
                     "no t_s column (time in seconds) in the header and no sample rate (time columns: " +
                         time_column_names() + "; or give the rate)");
  }
  dt_ns_ = 1e9 / rate;
  TimeAxisOptions to = o.time;
  if (to.nominal_dt_ns <= 0) to.nominal_dt_ns = static_cast<std::int64_t>(std::llround(dt_ns_));
  time_ = TimeAxisCheck(file, "t_s", to);
}

bool CsvRecordingSource::next(Frame& out) {
  if (!table_.next(row_)) {
    time_.finish();
    if (rows_ == 0) throw InputError(table_.file(), 0, "", "no data rows (the file has a header but no samples)");
    return false;
  }
  const std::string& file = table_.file();
  line_ = table_.line_number();
  std::int64_t t_ns = 0;
  if (t_col_) {
    t_ns = time_.push_value(row_[t_col_->index], t_col_->ns_per_unit, line_);
  } else {
    t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(rows_) * dt_ns_));
    time_.push(t_ns, line_);
  }
  // Every field but the unused values is written below (no zeroing of the whole frame per row).
  out.t_ns = t_ns;
  out.saturated = 0;
  const long long max_count = bits_ ? (1LL << *bits_) - 1 : 0;
  for (std::size_t c = 0; c < ch_col_.size(); ++c) {
    const double v = sign_.empty() ? row_[ch_col_[c]] : sign_[c] * row_[ch_col_[c]];
    if (!(std::fabs(v) <= max_abs_[c])) not_physical(c, v);
    if (layout_.channels[c].unit == Unit::counts) {
      if (v != std::floor(v))
        throw InputError(file, line_, layout_.channels[c].name, "counts must be integers, got " + fmt_d(v));
      if (bits_ && (v < 0 || v > static_cast<double>(max_count)))
        throw InputError(file, line_, layout_.channels[c].name,
                         "count " + fmt_d(v) + " outside 0.." + std::to_string(max_count) + " (" +
                             std::to_string(*bits_) + "-bit ADC)");
      if (bits_ && (v == 0 || v == static_cast<double>(max_count))) out.saturated |= 1U << c;
    }
    out.value[c] = v;
  }
  // Values past the layout are zeroed once per frame object (callers reuse one frame).
  if (&out != zeroed_) {
    for (std::size_t c = ch_col_.size(); c < kMaxChannels; ++c) out.value[c] = 0.0;
    zeroed_ = &out;
  }
  ++rows_;
  stamp(out);
  return true;
}

void CsvRecordingSource::not_physical(std::size_t c, double v) const {
  const UnitInfo u = unit_info(layout_.channels[c].unit);
  char b[160];
  std::snprintf(b, sizeof b, "value %.6g %s is not physical (|value| > %.6g %s): a corrupt line?", v,
                std::string(u.label).c_str(), u.max_abs, std::string(u.label).c_str());
  throw InputError(table_.file(), line_, layout_.channels[c].name, b);
}

SourcePosition CsvRecordingSource::position() const { return SourcePosition{table_.file(), line_}; }

// ---------------------------------------------------------------------------------------------------

CsvRecordingWriter::CsvRecordingWriter(const std::filesystem::path& path, std::optional<int> adc_bits)
    : path_(path), bits_(adc_bits) {
  if (bits_ && (*bits_ < 1 || *bits_ > 31)) throw std::invalid_argument("CsvRecordingWriter: adc_bits must be 1..31");
}

CsvRecordingWriter::CsvRecordingWriter(const std::filesystem::path& path, const Layout& layout,
                                       const RecordingInfo& info, std::optional<int> adc_bits)
    : CsvRecordingWriter(path, adc_bits) {
  open(layout, info);
}

void CsvRecordingWriter::open(const Layout& layout, const RecordingInfo& info) {
  if (file_ || closed_) throw std::logic_error("CsvRecordingWriter: open twice");
  if (layout.channels.empty()) throw std::invalid_argument("CsvRecordingWriter: no channels");
  if (layout.channels.size() > kMaxChannels) throw std::invalid_argument("CsvRecordingWriter: too many channels");
  for (const auto& c : layout.channels) {
    const auto u = unit_from_channel_name(c.name);
    if (!u || *u != c.unit)
      throw std::invalid_argument("CsvRecordingWriter: channel '" + c.name + "' lacks the suffix of its unit");
  }
  // Metadata first: a bad key must not leave a temporary behind.
  for (const auto& [k, v] : info.extra) {
    if (k == "adc_bits" && bits_) continue;
    if (k.empty() || k.find(':') != std::string::npos || k.find('\n') != std::string::npos ||
        v.find('\n') != std::string::npos)
      throw std::invalid_argument("CsvRecordingWriter: bad metadata key/value '" + k + "'");
  }
  layout_ = layout;
  file_.emplace(path_);
  auto& os = file_->stream();
  os << "# memsnav-recording: " << kRecordingFormatVersion << "\n";
  if (!info.profile.empty()) os << "# profile: " << info.profile << "\n";
  if (info.rate_hz > 0) os << "# rate_hz: " << fmt_d(info.rate_hz) << "\n";
  if (!info.device.empty()) os << "# device: " << info.device << "\n";
  if (bits_) os << "# adc_bits: " << *bits_ << "\n";
  for (const auto& [k, v] : info.extra) {
    if (k == "adc_bits" && bits_) continue;
    os << "# " << k << ": " << v << "\n";
  }
  os << "t_s";
  for (const auto& c : layout_.channels) os << "," << c.name;
  os << "\n";
}

void CsvRecordingWriter::write(const Frame& f) {
  if (closed_) throw std::invalid_argument("CsvRecordingWriter: write after close");
  if (!file_) throw std::logic_error("CsvRecordingWriter: write before open");
  if (prev_t_ns_ && f.t_ns <= *prev_t_ns_)
    throw std::invalid_argument("CsvRecordingWriter: time " + fmt_s(f.t_ns) + " s does not increase");
  line_.clear();
  line_ += fmt_s(f.t_ns);
  const long long max_count = bits_ ? (1LL << *bits_) - 1 : 0;
  for (std::size_t c = 0; c < layout_.channels.size(); ++c) {
    const double v = f.value[c];
    if (!std::isfinite(v))
      throw std::invalid_argument("CsvRecordingWriter: " + layout_.channels[c].name + " is not finite");
    if (layout_.channels[c].unit == Unit::counts &&
        (v != std::floor(v) || (bits_ && (v < 0 || v > static_cast<double>(max_count)))))
      throw std::invalid_argument("CsvRecordingWriter: " + layout_.channels[c].name + " = " + fmt_d(v) +
                                  " is not a valid count");
    line_ += ',';
    line_ += fmt_d(v);
  }
  line_ += '\n';
  file_->stream() << line_;
  prev_t_ns_ = f.t_ns;
  ++rows_;
}

void CsvRecordingWriter::close() {
  if (closed_) return;
  if (!file_) throw std::logic_error("CsvRecordingWriter: close before open");
  if (rows_ == 0) throw std::invalid_argument("CsvRecordingWriter: no rows written to " + path_.string());
  file_->commit();
  closed_ = true;
}

void CsvRecordingWriter::abort() {
  file_.reset();  // AtomicFile removes its uncommitted temporary
  closed_ = true;
}

// ---------------------------------------------------------------------------------------------------

bool is_mpu6050_header(const std::vector<std::string>& columns) {
  if (columns.size() != std::size(kMpu6050Columns)) return false;
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] != kMpu6050Columns[i]) return false;
  return true;
}

std::unique_ptr<Source> open_mpu6050(const std::filesystem::path& path, const SourceOptions& options) {
  CsvRecordingOptions co;
  co.table = options;
  co.table.time_column = "sec";
  co.table.column_units.clear();
  auto src = std::make_unique<CsvRecordingSource>(path, co);
  std::vector<std::string> cols{"sec"};
  for (const auto& c : src->layout().channels) cols.push_back(c.name);
  if (!is_mpu6050_header(cols)) {
    std::string want;
    for (const char* c : kMpu6050Columns) want += (want.empty() ? "" : ",") + std::string(c);
    throw InputError(path.string(), 1, "", "not an MPU6050 file: the header must be " + want);
  }
  return src;
}

}  // namespace memsnav::io
