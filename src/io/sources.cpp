#include "memsnav/io/sources.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <variant>

#include "memsnav/core/error.hpp"
#include "memsnav/io/ads1x15.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/imu_tk.hpp"
#include "memsnav/io/formats/legacy.hpp"
#include "memsnav/io/formats/pyshoe_mat.hpp"
#include "memsnav/io/formats/rtk.hpp"
#include "memsnav/io/formats/serial.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/formats/xio.hpp"
#include "memsnav/io/iio_source.hpp"
#include "memsnav/io/line_reader.hpp"
#include "memsnav/io/paced_source.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/source_spec.hpp"

namespace memsnav::io {

namespace {
namespace fs = std::filesystem;

struct Registry {
  std::mutex mu;
  std::map<std::string, SourceFactoryFn> schemes;
};
Registry& registry() {
  static Registry r;
  return r;
}

bool valid_scheme(const std::string& s) {
  if (s.size() < 2) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

CsvRecordingOptions csv_options(const SourceOptions& o) {
  CsvRecordingOptions co;
  co.adc_bits = o.table_adc_bits;       // given for every table
  if (o.adc_bits > 0) co.recording_adc_bits = o.adc_bits;  // the test bed's, for the project's recordings (0: unknown)
  co.table = o;
  return co;
}

std::unique_ptr<Source> open_csv(const std::string& path, const SourceOptions& o) {
  return std::make_unique<CsvRecordingSource>(path, csv_options(o));
}

// The first non-comment line of a file split at ',' (bare-path auto-detection; empty when unreadable).
std::vector<std::string> first_header(const std::string& path) {
  try {
    LineReader r(path);
    std::string_view line;
    while (r.next(line)) {
      const std::string_view t = trim(line);
      if (t.empty() || t.front() == '#') continue;
      std::vector<std::string_view> f;
      split_fields(t, ',', f);
      std::vector<std::string> cols;
      for (const auto x : f) cols.emplace_back(trim(x));
      return cols;
    }
  } catch (const InputError&) {
  }
  return {};
}

bool has_mat_extension(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".mat" || ext == ".MAT";
}

// A bare file path: PyShoe .mat, a run database (SQLite header), x-io NGIMU or MPU6050 by content,
// else the csv reader.
std::unique_ptr<Source> open_detected_file(const std::string& path, const SourceOptions& o) {
  if (has_mat_extension(path) && looks_like_pyshoe_mat(path)) return std::make_unique<PyShoeMatSource>(path, o);
  if (looks_like_run_store(path)) return open_run_source(path, o);
  const auto cols = first_header(path);
  if (is_mpu6050_header(cols)) return open_mpu6050(path, o);
  if (is_xio_header(cols)) return open_xio(path, o);
  return open_csv(path, o);
}

void check_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, 0, "", "is a directory, expected " + what);
}

// A parsed spec opened: the device or the files it names.
struct SpecOpener {
  const std::string& spec;  // its text, for the errors of what is opened
  const SourceOptions& o;
  std::unique_ptr<Source> operator()(const SimSpec& s) const { return open_sim_source(s, spec, o); }
  std::unique_ptr<Source> operator()(const IioSourceSpec& s) const { return open_iio_source(s, o); }  // Linux IIO
  std::unique_ptr<Source> operator()(const I2cSourceSpec& s) const { return open_i2c_source(s, o); }  // ADS1x15
  std::unique_ptr<Source> operator()(const SerialSpec& s) const { return open_serial_source(s, o); }
  std::unique_ptr<Source> operator()(const ImuTkSpec& s) const {
    if (!s.acc.empty()) check_file(s.acc.string(), "an imu_tk text file");
    if (!s.gyro.empty()) check_file(s.gyro.string(), "an imu_tk text file");
    return std::make_unique<ImuTkSource>(s.acc, s.gyro, o);
  }
};

void add_builtins(std::map<std::string, SourceFactoryFn>& s) {
  s.emplace("legacy", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    return std::make_unique<LegacyFolderSource>(rest, o.adc_bits);
  });
  s.emplace("csv", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    check_file(rest, "a CSV file");
    return open_csv(rest, o);
  });
  s.emplace("mpu6050", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    check_file(rest, "an MPU6050 CSV file");
    return open_mpu6050(rest, o);
  });
  s.emplace("pyshoe", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    check_file(rest, "a PyShoe .mat file");
    return std::make_unique<PyShoeMatSource>(rest, o);
  });
  s.emplace("xio", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    check_file(rest, "an x-io NGIMU CSV file");
    return open_xio(rest, o);
  });
  s.emplace("rtkimu", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    check_file(rest, "an rtk-imu-walk IMU log");
    return open_rtkimu(rest, o);
  });
  s.emplace("rundb", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    return open_run_source(rest, o);
  });
  // Any recording, delivered at its own time stamps (io/paced_source.hpp).
  s.emplace("replay", [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
    return std::make_unique<PacedSource>(open_source(rest, o));
  });
  // sim, iio, i2c, serial, imu_tk: parsed by parse_source_spec (io/source_spec.hpp), then opened.
  for (const std::string& scheme : spec_source_schemes())
    s.emplace(scheme, [scheme](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
      const std::string spec = scheme + ":" + rest;
      return std::visit(SpecOpener{spec, o}, parse_source_spec(spec).value());  // a covered scheme: never empty
    });
}
}  // namespace

void register_builtin_sources() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto& r = registry();
    std::lock_guard lock(r.mu);
    add_builtins(r.schemes);  // emplace: a scheme registered earlier by the user is kept
  });
}

void register_source_scheme(std::string scheme, SourceFactoryFn fn) {
  if (!valid_scheme(scheme)) throw std::invalid_argument("bad source scheme name '" + scheme + "'");
  if (!fn) throw std::invalid_argument("empty factory for source scheme '" + scheme + "'");
  register_builtin_sources();  // so that a user's replacement of a built-in is not overwritten later
  auto& r = registry();
  std::lock_guard lock(r.mu);
  r.schemes[std::move(scheme)] = std::move(fn);
}

std::vector<std::string> source_schemes() {
  register_builtin_sources();
  auto& r = registry();
  std::lock_guard lock(r.mu);
  std::vector<std::string> out;
  for (const auto& [k, v] : r.schemes) out.push_back(k);
  return out;
}

namespace {

// Schemes whose sources read a file to its end and can be opened again (the rate estimate of the time
// policy rate); the others are streams.
bool file_scheme(const std::string& scheme) {
  for (const char* s : {"csv", "legacy", "imu_tk", "mpu6050", "pyshoe", "xio", "rtkimu", "rundb"})
    if (scheme == s) return true;
  return false;
}

std::unique_ptr<Source> open_unwrapped(const std::string& spec, const SourceOptions& options);

}  // namespace

std::unique_ptr<Source> open_source(const std::string& spec, const SourceOptions& asked) {
  register_builtin_sources();
  SourceOptions options = asked;
  if (options.time_policy) options.time.duplicates = *options.time_policy;
  if (spec.empty()) throw InputError("<source>", 0, "", "empty source spec");
  if (options.time.duplicates != TimeAxisOptions::Duplicates::rate) return open_unwrapped(spec, options);
  const auto colon = spec.find(':');
  const std::string scheme = colon == std::string::npos ? std::string() : spec.substr(0, colon);
  bool registered = false;
  if (valid_scheme(scheme)) {
    const auto known = source_schemes();
    registered = std::find(known.begin(), known.end(), scheme) != known.end();
  }
  if (registered && scheme == "replay") return open_unwrapped(spec, options);  // its inner source is retimed
  const bool file = !registered || file_scheme(scheme);
  return open_retimed([&] { return open_unwrapped(spec, options); }, file, spec, options);
}

namespace {

std::unique_ptr<Source> open_unwrapped(const std::string& spec, const SourceOptions& options) {
  const auto colon = spec.find(':');
  SourceFactoryFn fn;
  std::string rest = spec;
  if (colon != std::string::npos && valid_scheme(spec.substr(0, colon))) {
    const std::string scheme = spec.substr(0, colon);
    rest = spec.substr(colon + 1);
    {
      auto& r = registry();
      std::lock_guard lock(r.mu);
      const auto it = r.schemes.find(scheme);
      if (it != r.schemes.end()) fn = it->second;
    }
    if (!fn) {
      std::error_code ec;
      if (!fs::exists(spec, ec)) {
        std::string known;
        for (const auto& s : source_schemes()) known += (known.empty() ? "" : ", ") + s + ":";
        throw InputError(spec, 0, "", "unknown source scheme '" + scheme + ":' (known: " + known + ")");
      }
      rest = spec;  // a path that happens to contain ':'
    }
    if (fn && rest.empty()) throw InputError(spec, 0, "", "nothing after '" + scheme + ":'");
  }
  if (!fn) {
    std::error_code ec;
    if (fs::is_directory(rest, ec)) return std::make_unique<LegacyFolderSource>(rest, options.adc_bits);
    if (!fs::exists(rest, ec))
      throw InputError(rest, 0, "", "no such file or folder (source specs: legacy:DIR, csv:FILE, or a path)");
    return open_detected_file(rest, options);
  }
  return fn(rest, options);
}

}  // namespace

}  // namespace memsnav::io
