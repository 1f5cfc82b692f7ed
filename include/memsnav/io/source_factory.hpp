#pragma once
// One entry point for every data source of `memsnav run` (and any other command that replays data):
//   "legacy:DIR"   a legacy folder (timing.txt, accelx.txt, accely.txt, gyro.txt)  -> LegacyFolderSource
//   "csv:FILE"     a CSV recording (docs/recording-format.md)                       -> CsvRecordingSource
//   bare path      an existing folder -> legacy, an existing file -> csv
//   "SCHEME:REST"  any scheme registered with register_source_scheme() (the simulator adds "sim:")
// Registration from another translation unit uses a static SourceSchemeRegistrar; the registry is a
// function-local static, so registration order against other statics does not matter.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "memsnav/core/source.hpp"

namespace memsnav::io {

/// Settings a source may use; each source ignores what it does not need.
struct SourceOptions {
  std::uint64_t seed = 1;                 ///< seed for sources that draw random numbers (simulator)
  int adc_bits = 10;                      ///< ADC resolution for counts range checks, bits
  std::string testbed = "testbed-2007";   ///< test-bed profile name or path (profiles/)
  std::size_t frames_hint = 0;            ///< frames the caller expects to consume (0 = unknown); a
                                          ///< generated source may use it as its length
  double rate_hz = 0.0;                   ///< wanted sample rate for generated sources, Hz (0 = default)
};

/// Makes a source from the part of the spec after "scheme:".
using SourceFactoryFn = std::function<std::unique_ptr<Source>(const std::string& rest, const SourceOptions&)>;

/// Add (or replace) a scheme. Scheme names: [a-z0-9_-]+, at least 2 characters (so that "C:" style
/// drive letters are never taken for schemes). Throws std::invalid_argument on a bad name or empty fn.
void register_source_scheme(std::string scheme, SourceFactoryFn fn);
/// Registered scheme names, sorted (includes the built-in "csv" and "legacy").
std::vector<std::string> source_schemes();

/// Open a source from a spec (see the file comment). Throws InputError naming the spec when the scheme
/// is unknown or the path does not exist, and whatever the source's constructor throws.
std::unique_ptr<Source> open_source(const std::string& spec, const SourceOptions& options);

/// Static registrar: `const memsnav::io::SourceSchemeRegistrar reg{"sim", make_sim};` in any .cpp that
/// is linked into the executable (apps/memsnav/ files always are).
struct SourceSchemeRegistrar {
  SourceSchemeRegistrar(std::string scheme, SourceFactoryFn fn) { register_source_scheme(std::move(scheme), std::move(fn)); }
};

}  // namespace memsnav::io
