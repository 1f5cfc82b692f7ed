#include "memsnav/io/source_factory.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "memsnav/core/error.hpp"
#include "memsnav/io/csv_recording.hpp"
#include "memsnav/io/legacy_source.hpp"

namespace memsnav::io {

namespace {
namespace fs = std::filesystem;

struct Registry {
  std::mutex mu;
  std::map<std::string, SourceFactoryFn> schemes;
};
Registry& registry() {
  static Registry r;
  static const bool builtins = [] {
    r.schemes["legacy"] = [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
      return std::make_unique<LegacyFolderSource>(rest, o.adc_bits);
    };
    r.schemes["csv"] = [](const std::string& rest, const SourceOptions& o) -> std::unique_ptr<Source> {
      CsvRecordingOptions co;
      co.adc_bits = o.adc_bits;
      return std::make_unique<CsvRecordingSource>(rest, co);
    };
    return true;
  }();
  (void)builtins;
  return r;
}

bool valid_scheme(const std::string& s) {
  if (s.size() < 2) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}
}  // namespace

void register_source_scheme(std::string scheme, SourceFactoryFn fn) {
  if (!valid_scheme(scheme)) throw std::invalid_argument("bad source scheme name '" + scheme + "'");
  if (!fn) throw std::invalid_argument("empty factory for source scheme '" + scheme + "'");
  auto& r = registry();
  std::lock_guard lock(r.mu);
  r.schemes[std::move(scheme)] = std::move(fn);
}

std::vector<std::string> source_schemes() {
  auto& r = registry();
  std::lock_guard lock(r.mu);
  std::vector<std::string> out;
  for (const auto& [k, v] : r.schemes) out.push_back(k);
  return out;
}

std::unique_ptr<Source> open_source(const std::string& spec, const SourceOptions& options) {
  if (spec.empty()) throw InputError("<source>", 0, "", "empty source spec");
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
    CsvRecordingOptions co;
    co.adc_bits = options.adc_bits;
    return std::make_unique<CsvRecordingSource>(rest, co);
  }
  return fn(rest, options);
}

}  // namespace memsnav::io
