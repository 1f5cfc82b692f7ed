#include "memsnav/io/csv_recording.hpp"

#include <cmath>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/parse.hpp"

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
}  // namespace

CsvRecordingSource::CsvRecordingSource(const std::filesystem::path& path, CsvRecordingOptions options)
    : table_(path, TableOptions{',', true, 0, false, false}), bits_(options.adc_bits) {
  const std::string& file = table_.file();
  const std::size_t header_line = table_.line_number();
  // Metadata.
  for (const auto& [key, value] : table_.metadata()) {
    if (key == "memsnav-recording") {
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
        if (bits_ && *bits_ != b)
          throw InputError(file, 0, "adc_bits",
                           "the file says " + value + " bits but the test bed has " + std::to_string(*bits_));
        bits_ = static_cast<int>(b);
      }
      info_.extra.emplace_back(key, value);
    }
  }
  if (info_.device.empty()) info_.device = "replay:" + file;
  // Header.
  const auto& cols = table_.columns();
  bool have_t = false;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string& name = cols[i];
    for (std::size_t j = 0; j < i; ++j)
      if (cols[j] == name) throw InputError(file, header_line, name, "duplicate column");
    if (name == "t_s") {
      have_t = true;
      t_col_ = i;
      continue;
    }
    const auto unit = unit_from_channel_name(name);
    if (!unit)
      throw InputError(file, header_line, name,
                       "channel name has no unit suffix (expected e.g. acc_x_counts, gyro_z_dps, supply_V; "
                       "suffixes: counts V mV g mps2 dps radps degC K deg rad m)");
    layout_.channels.push_back(ChannelInfo{name, *unit});
    ch_col_.push_back(i);
  }
  if (!have_t) throw InputError(file, header_line, "t_s", "no t_s column (time in seconds) in the header");
  if (layout_.channels.empty()) throw InputError(file, header_line, "", "no channel columns besides t_s");
  if (layout_.channels.size() > kMaxChannels)
    throw InputError(file, header_line, "",
                     std::to_string(layout_.channels.size()) + " channels, at most " + std::to_string(kMaxChannels));
}

bool CsvRecordingSource::next(Frame& out) {
  if (!table_.next(row_)) return false;
  const std::string& file = table_.file();
  const std::size_t line = table_.line_number();
  const double t_s = row_[t_col_];
  const std::int64_t t_ns = seconds_to_ns(t_s);  // finite: the table rejected NaN/inf
  if (prev_t_ns_) {
    if (t_ns == *prev_t_ns_)
      throw InputError(file, line, "t_s",
                       "duplicate timestamp " + fmt_s(t_ns) + " s (same as line " + std::to_string(prev_line_) + ")");
    if (t_ns < *prev_t_ns_)
      throw InputError(file, line, "t_s",
                       "time goes backwards: " + fmt_s(t_ns) + " s after " + fmt_s(*prev_t_ns_) + " s (line " +
                           std::to_string(prev_line_) + ")");
  }
  out = Frame{};
  out.t_ns = t_ns;
  const long long max_count = bits_ ? (1LL << *bits_) - 1 : 0;
  for (std::size_t c = 0; c < ch_col_.size(); ++c) {
    const double v = row_[ch_col_[c]];
    if (layout_.channels[c].unit == Unit::counts) {
      if (v != std::floor(v))
        throw InputError(file, line, layout_.channels[c].name, "counts must be integers, got " + fmt_d(v));
      if (bits_ && (v < 0 || v > static_cast<double>(max_count)))
        throw InputError(file, line, layout_.channels[c].name,
                         "count " + fmt_d(v) + " outside 0.." + std::to_string(max_count) + " (" +
                             std::to_string(*bits_) + "-bit ADC)");
      if (bits_ && (v == 0 || v == static_cast<double>(max_count))) out.saturated |= 1U << c;
    }
    out.value[c] = v;
  }
  prev_t_ns_ = t_ns;
  prev_line_ = line;
  ++rows_;
  return true;
}

CsvRecordingWriter::CsvRecordingWriter(const std::filesystem::path& path, const Layout& layout,
                                       const RecordingInfo& info, std::optional<int> adc_bits)
    : file_(path), layout_(layout), bits_(adc_bits) {
  if (layout_.channels.empty()) throw std::invalid_argument("CsvRecordingWriter: no channels");
  if (layout_.channels.size() > kMaxChannels) throw std::invalid_argument("CsvRecordingWriter: too many channels");
  for (const auto& c : layout_.channels) {
    const auto u = unit_from_channel_name(c.name);
    if (!u || *u != c.unit)
      throw std::invalid_argument("CsvRecordingWriter: channel '" + c.name + "' lacks the suffix of its unit");
  }
  if (bits_ && (*bits_ < 1 || *bits_ > 31)) throw std::invalid_argument("CsvRecordingWriter: adc_bits must be 1..31");
  auto& os = file_.stream();
  os << "# memsnav-recording: " << kRecordingFormatVersion << "\n";
  if (!info.profile.empty()) os << "# profile: " << info.profile << "\n";
  if (info.rate_hz > 0) os << "# rate_hz: " << fmt_d(info.rate_hz) << "\n";
  if (!info.device.empty()) os << "# device: " << info.device << "\n";
  if (bits_) os << "# adc_bits: " << *bits_ << "\n";
  for (const auto& [k, v] : info.extra) {
    if (k == "adc_bits" && bits_) continue;
    if (k.empty() || k.find(':') != std::string::npos || k.find('\n') != std::string::npos ||
        v.find('\n') != std::string::npos)
      throw std::invalid_argument("CsvRecordingWriter: bad metadata key/value '" + k + "'");
    os << "# " << k << ": " << v << "\n";
  }
  os << "t_s";
  for (const auto& c : layout_.channels) os << "," << c.name;
  os << "\n";
}

void CsvRecordingWriter::write(const Frame& f) {
  if (closed_) throw std::invalid_argument("CsvRecordingWriter: write after close");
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
  file_.stream() << line_;
  prev_t_ns_ = f.t_ns;
  ++rows_;
}

void CsvRecordingWriter::close() {
  if (closed_) return;
  if (rows_ == 0) throw std::invalid_argument("CsvRecordingWriter: no rows written to " + file_.path().string());
  file_.commit();
  closed_ = true;
}

}  // namespace memsnav::io
