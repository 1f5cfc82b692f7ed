#include "memsnav/io/legacy_folder.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/line_reader.hpp"
#include "memsnav/io/parse.hpp"

namespace memsnav::io {

namespace fs = std::filesystem;

namespace {

// Channel order inside the reader/writer: time, accel X, accel Y, gyro.
constexpr std::array<const char*, 4> kInputFiles = {legacy_files::kTiming, legacy_files::kAccelX,
                                                    legacy_files::kAccelY, legacy_files::kGyro};
constexpr std::array<const char*, 4> kFields = {"t_s", "acc_x_counts", "acc_y_counts", "gyro_z_counts"};

fs::path input_path(const fs::path& dir, const char* name) {
  fs::path p = dir / name;
  if (!fs::exists(p)) {
    fs::path xz = p;
    xz += ".xz";
    if (fs::exists(xz)) return xz;
  }
  return p;
}

// Plain decimal seconds ("12.345", "-0.5", up to 9 fraction digits) -> exact ns. False when the token
// needs the general parser (exponent, more digits, anything else).
bool fast_seconds_to_ns(std::string_view tok, std::int64_t& out) {
  const char* p = tok.data();
  const char* e = p + tok.size();
  bool neg = false;
  if (p != e && (*p == '-' || *p == '+')) {
    neg = *p == '-';
    ++p;
  }
  std::int64_t ip = 0;
  int idigits = 0;
  while (p != e && *p >= '0' && *p <= '9') {
    ip = ip * 10 + (*p - '0');
    ++p;
    if (++idigits > 9) return false;
  }
  std::int64_t frac = 0;
  int fdigits = 0;
  if (p != e && *p == '.') {
    ++p;
    while (p != e && *p >= '0' && *p <= '9') {
      if (fdigits == 9) return false;
      frac = frac * 10 + (*p - '0');
      ++p;
      ++fdigits;
    }
  }
  if (p != e || idigits + fdigits == 0) return false;
  static constexpr std::int64_t kPow10[] = {1000000000, 100000000, 10000000, 1000000, 100000,
                                            10000,      1000,      100,      10,      1};
  const std::int64_t ns = ip * kNsPerS + frac * kPow10[fdigits];
  out = neg ? -ns : ns;
  return true;
}

std::int64_t parse_time_ns(std::string_view line, const std::string& file, std::size_t line_no) {
  std::string_view tok = trim(line);
  std::int64_t ns = 0;
  if (fast_seconds_to_ns(tok, ns)) return ns;
  const double t_s = parse_double(tok, file, line_no, "t_s");  // throws for garbage, NaN, inf
  try {
    return seconds_to_ns(t_s);
  } catch (const std::invalid_argument&) {
    throw InputError(file, line_no, "t_s", "time out of range: '" + shown_excerpt(tok) + "' s");
  }
}

std::int64_t parse_count(std::string_view line, const std::string& file, std::size_t line_no,
                         const char* field, std::int64_t max_count, int bits) {
  std::string_view tok = line;
  // Fast path: a plain run of digits (the report's files).
  std::int64_t v = 0;
  bool fast = !tok.empty() && tok.size() <= 12;
  if (fast) {
    for (const char c : tok) {
      if (c < '0' || c > '9') {
        fast = false;
        break;
      }
      v = v * 10 + (c - '0');
    }
  }
  if (!fast) v = parse_integer(tok, file, line_no, field);  // "512.0" ok; "512.5", NaN, garbage throw
  if (v < 0 || v > max_count)
    throw InputError(file, line_no, field,
                     "count " + std::to_string(v) + " outside 0 .. " + std::to_string(max_count) + " (" +
                         std::to_string(bits) + "-bit ADC)");
  return v;
}

std::string format_ns_as_s(std::int64_t t_ns) {
  char buf[40];
  const std::size_t n = format_seconds(t_ns, buf);
  return std::string(buf, n) + " s";
}

// Buffered writer on an AtomicFile: to_chars into a 64 KiB buffer, one write() per buffer.
class OutBuf {
 public:
  explicit OutBuf(const fs::path& path) : file_(path) { buf_.resize(kSize); }
  void put_double(double v) {
    if (n_ + 40 > kSize) flush();
    n_ += format_double(v, buf_.data() + n_);
    buf_[n_++] = '\n';
  }
  void put_int(std::int64_t v) {
    if (n_ + 40 > kSize) flush();
    const auto r = std::to_chars(buf_.data() + n_, buf_.data() + n_ + 32, v);
    n_ = static_cast<std::size_t>(r.ptr - buf_.data());
    buf_[n_++] = '\n';
  }
  void put_seconds(std::int64_t t_ns) {
    if (n_ + 40 > kSize) flush();
    n_ += format_seconds(t_ns, buf_.data() + n_);
    buf_[n_++] = '\n';
  }
  void flush() {
    file_.stream().write(buf_.data(), static_cast<std::streamsize>(n_));
    n_ = 0;
  }
  void commit() {
    flush();
    file_.commit();
  }

 private:
  static constexpr std::size_t kSize = 1 << 16;
  AtomicFile file_;
  std::vector<char> buf_;
  std::size_t n_ = 0;
};

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

}  // namespace

std::size_t format_double(double v, char* buf) {
  const auto r = std::to_chars(buf, buf + 32, v);  // shortest round-trip form
  return static_cast<std::size_t>(r.ptr - buf);
}

std::size_t format_seconds(std::int64_t t_ns, char* buf) {
  char* p = buf;
  // Work with the magnitude in unsigned to cover INT64_MIN.
  std::uint64_t mag = static_cast<std::uint64_t>(t_ns);
  if (t_ns < 0) {
    *p++ = '-';
    mag = 0 - mag;
  }
  const std::uint64_t ip = mag / 1000000000u;
  std::uint64_t frac = mag % 1000000000u;
  p = std::to_chars(p, buf + 32, ip).ptr;
  if (frac != 0) {
    *p++ = '.';
    char digits[9];
    for (int i = 8; i >= 0; --i) {
      digits[i] = static_cast<char>('0' + frac % 10);
      frac /= 10;
    }
    int last = 8;
    while (digits[last] == '0') --last;
    std::memcpy(p, digits, static_cast<std::size_t>(last + 1));
    p += last + 1;
  }
  return static_cast<std::size_t>(p - buf);
}

// ---------------------------------------------------------------------------------------------------
// Reader

struct LegacyFolderReader::Impl {
  std::array<std::unique_ptr<LineReader>, 4> in;
  std::array<std::string, 4> names;
  int bits = 10;
  std::int64_t max_count = 1023;
  std::optional<TimeAxisCheck> time;
};

LegacyFolderReader::LegacyFolderReader(const fs::path& dir, int adc_bits) : impl_(std::make_unique<Impl>()) {
  if (adc_bits < 1 || adc_bits > 31)
    throw std::invalid_argument("adc_bits must be 1..31, got " + std::to_string(adc_bits));
  impl_->bits = adc_bits;
  impl_->max_count = (std::int64_t{1} << adc_bits) - 1;
  for (std::size_t k = 0; k < 4; ++k) {
    const fs::path p = input_path(dir, kInputFiles[k]);
    impl_->in[k] = std::make_unique<LineReader>(p);  // InputError "cannot open" names the file
    impl_->names[k] = impl_->in[k]->name();
  }
  impl_->time.emplace(impl_->names[0], std::string(kFields[0]));
}

LegacyFolderReader::~LegacyFolderReader() = default;

bool LegacyFolderReader::next(LegacySample& s) {
  Impl& m = *impl_;
  std::string_view line;
  if (!m.in[0]->next(line)) {
    if (n_ == 0) throw InputError(m.names[0], 1, kFields[0], "empty file, expected one time in seconds per line");
    for (std::size_t k = 1; k < 4; ++k) {
      if (m.in[k]->next(line))
        throw InputError(m.names[k], m.in[k]->line_number(), kFields[k],
                         "different lengths: this file has more values than " + std::string(kInputFiles[0]) +
                             " (" + std::to_string(n_) + " lines)");
    }
    return false;
  }
  const std::size_t line_no = m.in[0]->line_number();
  const std::int64_t t = parse_time_ns(line, m.names[0], line_no);
  m.time->push(t, line_no);  // the one monotonic / duplicate check
  std::int64_t c[3];
  for (std::size_t k = 1; k < 4; ++k) {
    if (!m.in[k]->next(line)) {
      if (n_ == 0) throw InputError(m.names[k], 1, kFields[k], "empty file, expected one ADC count per line");
      throw InputError(m.names[k], n_ + 1, kFields[k],
                       "different lengths: file ends after " + std::to_string(n_) + " values but " +
                           std::string(kInputFiles[0]) + " has more");
    }
    c[k - 1] = parse_count(trim(line), m.names[k], m.in[k]->line_number(), kFields[k], m.max_count, m.bits);
  }
  s.t_ns = t;
  s.acc_x_counts = c[0];
  s.acc_y_counts = c[1];
  s.gyro_counts = c[2];
  s.saturated = 0;
  for (std::size_t k = 0; k < 3; ++k)
    if (c[k] == 0 || c[k] == m.max_count) s.saturated |= 1U << k;
  ++n_;
  return true;
}

// ---------------------------------------------------------------------------------------------------
// cal.txt

legacy::Bias read_cal_file(const fs::path& path, double vref_V) {
  static constexpr const char* kCalFields[] = {"acc_x_bias_V", "acc_y_bias_V", "gyro_bias_V"};
  const std::string name = path.string();
  if (!fs::exists(path))
    throw InputError(name, 0, "", "missing calibration: no cal.txt (three lines: bias of accel X, accel Y, gyro "
                                  "in V); give --calibrate-first N to take it from the first N samples");
  LineReader r(path);
  double v[3] = {0.0, 0.0, 0.0};
  std::size_t got = 0;
  std::string_view line;
  while (r.next(line)) {
    const std::string_view tok = trim(line);
    if (tok.empty()) {
      // Trailing blank lines are tolerated; a blank line between values is not.
      continue;
    }
    if (got == 3)
      throw InputError(name, r.line_number(), "", "malformed cal.txt: more than three values (bias of accel X, "
                                                  "accel Y, gyro in V)");
    if (got < r.line_number() - 1)
      throw InputError(name, r.line_number() - 1, kCalFields[got], "malformed cal.txt: empty line");
    const double b = parse_double(tok, name, r.line_number(), kCalFields[got]);
    if (b < 0.0 || b > vref_V)
      throw InputError(name, r.line_number(), kCalFields[got],
                       "bias " + shown_excerpt(tok) + " V outside the ADC range 0 .. " + std::to_string(vref_V) +
                           " V (cal.txt holds volts, not counts)");
    v[got++] = b;
  }
  if (got < 3)
    throw InputError(name, got + 1, kCalFields[got],
                     "malformed cal.txt: expected three lines (bias of accel X, accel Y, gyro in V), found " +
                         std::to_string(got));
  return legacy::Bias{v[0], v[1], v[2]};
}

void write_cal_file(const fs::path& path, const legacy::Bias& bias) {
  std::string s;
  char buf[40];
  for (const double b : {bias.acc_x_V, bias.acc_y_V, bias.gyro_V}) {
    s.append(buf, format_double(b, buf));
    s += '\n';
  }
  write_file_atomic(path, s);
}

// ---------------------------------------------------------------------------------------------------
// Writer

struct LegacyFolderWriter::Impl {
  fs::path dir;
  std::int64_t max_count = 1023;
  std::vector<std::unique_ptr<OutBuf>> out;  // timing, accelx, accely, gyro
  std::optional<legacy::Bias> bias;
  std::size_t n = 0;
  std::int64_t t_prev_ns = 0;
  bool closed = false;
};

LegacyFolderWriter::LegacyFolderWriter(const fs::path& dir, int adc_bits) : impl_(std::make_unique<Impl>()) {
  if (adc_bits < 1 || adc_bits > 31)
    throw std::invalid_argument("adc_bits must be 1..31, got " + std::to_string(adc_bits));
  impl_->dir = dir;
  impl_->max_count = (std::int64_t{1} << adc_bits) - 1;
  fs::create_directories(dir);
  for (const char* f : kInputFiles) impl_->out.push_back(std::make_unique<OutBuf>(dir / f));
}

LegacyFolderWriter::~LegacyFolderWriter() = default;  // OutBuf/AtomicFile remove uncommitted temporaries

void LegacyFolderWriter::push(std::int64_t t_ns, std::int64_t acc_x_counts, std::int64_t acc_y_counts,
                              std::int64_t gyro_counts) {
  Impl& m = *impl_;
  if (m.closed) throw std::logic_error("LegacyFolderWriter: push after close");
  if (m.n > 0 && t_ns <= m.t_prev_ns)
    throw std::invalid_argument("LegacyFolderWriter: time " + format_ns_as_s(t_ns) + " does not increase (after " +
                                format_ns_as_s(m.t_prev_ns) + ")");
  for (const std::int64_t c : {acc_x_counts, acc_y_counts, gyro_counts})
    if (c < 0 || c > m.max_count)
      throw std::invalid_argument("LegacyFolderWriter: count " + std::to_string(c) + " outside 0 .. " +
                                  std::to_string(m.max_count));
  m.out[0]->put_seconds(t_ns);
  m.out[1]->put_int(acc_x_counts);
  m.out[2]->put_int(acc_y_counts);
  m.out[3]->put_int(gyro_counts);
  m.t_prev_ns = t_ns;
  ++m.n;
}

void LegacyFolderWriter::set_bias(const legacy::Bias& bias) { impl_->bias = bias; }

std::size_t LegacyFolderWriter::samples() const { return impl_->n; }

void LegacyFolderWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  if (m.n == 0) throw std::invalid_argument("LegacyFolderWriter: no samples to write");
  // Results of an earlier pipeline run (and a cal.txt we are not replacing) belong to another recording.
  for (const char* f : legacy_files::kOutputs) remove_quietly(m.dir / f);
  if (!m.bias) remove_quietly(m.dir / legacy_files::kCal);
  for (auto& o : m.out) o->commit();
  if (m.bias) write_cal_file(m.dir / legacy_files::kCal, *m.bias);
  m.closed = true;
}

// ---------------------------------------------------------------------------------------------------
// The pipeline over a folder

namespace {

legacy::Bias bias_from_first_samples(const fs::path& in_dir, const legacy::Params& p, std::size_t n_cal) {
  LegacyFolderReader r(in_dir, p.adc_bits);
  legacy::BiasAccumulator acc(p);
  LegacySample s;
  while (acc.count() < n_cal && r.next(s))
    acc.push(static_cast<double>(s.acc_x_counts), static_cast<double>(s.acc_y_counts),
             static_cast<double>(s.gyro_counts));
  if (acc.count() < n_cal)
    throw InputError(input_path(in_dir, legacy_files::kTiming).string(), acc.count(), "t_s",
                     "a bias from the first " + std::to_string(n_cal) + " samples needs " + std::to_string(n_cal) +
                         " samples, the recording has " + std::to_string(acc.count()));
  return acc.bias();
}

}  // namespace

legacy::Bias resolve_bias(const fs::path& in_dir, const LegacyProcessOptions& o, BiasSource* source) {
  if (o.bias) {
    if (source) *source = BiasSource::given;
    return *o.bias;
  }
  if (o.calibrate_first > 0) {
    if (source) *source = BiasSource::first_samples;
    return bias_from_first_samples(in_dir, o.params, o.calibrate_first);
  }
  if (source) *source = BiasSource::cal_file;
  return read_cal_file(in_dir / legacy_files::kCal, o.params.vref_V);
}

namespace {

legacy::Result run_pipeline(const fs::path& in_dir, const fs::path& out_dir, const LegacyProcessOptions& o,
                            legacy::Bias* bias_used, BiasSource* source, ClipSummary* clipped) {
  try {
    o.params.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError("<options>", 0, "", e.what());
  }
  BiasSource src{};
  const legacy::Bias bias = resolve_bias(in_dir, o, &src);
  if (bias_used) *bias_used = bias;
  if (source) *source = src;

  LegacyFolderReader reader(in_dir, o.params.adc_bits);
  legacy::Integrator integ(o.params, bias);
  std::vector<std::unique_ptr<OutBuf>> out;
  if (o.write_intermediates) {
    fs::create_directories(out_dir);
    for (const char* f : legacy_files::kOutputs) out.push_back(std::make_unique<OutBuf>(out_dir / f));
  }
  LegacySample s;
  ClipCounter clips(legacy_layout());
  Frame clip_frame;
  while (reader.next(s)) {
    clip_frame.t_ns = s.t_ns;
    clip_frame.saturated = s.saturated;
    clips.add(clip_frame);
    const bool interval = integ.push(s.t_ns, static_cast<double>(s.acc_x_counts),
                                     static_cast<double>(s.acc_y_counts), static_cast<double>(s.gyro_counts));
    if (out.empty()) continue;
    const legacy::SampleValues& sv = integ.last_sample();
    out[0]->put_double(sv.acc_x_cal_V);
    out[1]->put_double(sv.acc_y_cal_V);
    out[2]->put_double(sv.gyro_cal_V);
    if (interval) {
      const legacy::IntervalValues& iv = integ.last_interval();
      out[3]->put_double(iv.dx_m);
      out[4]->put_double(iv.dy_m);
      out[5]->put_double(iv.G_deg);
      out[6]->put_double(iv.X_m);
      out[7]->put_double(iv.Y_m);
    }
  }
  if (integ.samples() < 2)
    throw InputError(input_path(in_dir, legacy_files::kTiming).string(), integ.samples(), "t_s",
                     "only one sample: the pipeline needs at least 2 (one interval)");
  for (auto& b : out) b->commit();
  if (clipped) *clipped = clips.summary();
  return integ.result();
}

}  // namespace

const Layout& legacy_layout() {
  static const Layout layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  return layout;
}

legacy::Result process_legacy_folder(const fs::path& in_dir, const fs::path& out_dir, const LegacyProcessOptions& options,
                                     legacy::Bias* bias_used, BiasSource* source, ClipSummary* clipped) {
  // The new set is written beside the old one (temporaries) and renamed only after every sample was
  // computed: a failed run removes its temporaries (AtomicFile) and keeps an earlier run's good
  // outputs as they were.
  return run_pipeline(in_dir, out_dir, options, bias_used, source, clipped);
}

}  // namespace memsnav::io
