#include "memsnav/io/sink.hpp"

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/legacy.hpp"
#include "memsnav/io/run_store.hpp"

namespace memsnav::io {

namespace {
RunStoreOptions run_options(const SinkOptions& o) {
  RunStoreOptions r;
  r.adc_bits = o.adc_bits;
  return r;
}
}  // namespace

std::unique_ptr<RecordingSink> make_sink(const std::string& spec, const SinkOptions& options) {
  if (spec.empty()) throw InputError("<sink>", 0, "", "empty recording spec");
  const auto starts = [&](const char* p) { return spec.rfind(p, 0) == 0; };
  const auto ends = [&](const std::string& suf) {
    return spec.size() >= suf.size() && spec.compare(spec.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (starts("csv:")) return std::make_unique<CsvRecordingWriter>(spec.substr(4), options.adc_bits);
  if (starts("legacy:")) return std::make_unique<LegacyFolderSink>(spec.substr(7), options.adc_bits.value_or(10));
  if (starts("rundb:")) return std::make_unique<RunStoreWriter>(spec.substr(6), run_options(options));
  if (ends(".db")) return std::make_unique<RunStoreWriter>(spec, run_options(options));
  if (ends(".csv")) return std::make_unique<CsvRecordingWriter>(spec, options.adc_bits);
  return std::make_unique<LegacyFolderSink>(spec, options.adc_bits.value_or(10));
}

}  // namespace memsnav::io
