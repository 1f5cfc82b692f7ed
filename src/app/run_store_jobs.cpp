#include "memsnav/app/run_store_jobs.hpp"

#include <memory>
#include <stdexcept>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::app {

VerifyRunResult verify_run(const VerifyRunRequest& request) {
  if (request.file.empty()) throw RequestError("file", "a run database is required");
  return {io::verify_run(request.file), request.file};
}

namespace {
std::optional<int> run_adc_bits(const RecordingInfo& info) {
  for (const auto& [k, v] : info.extra)
    if (k == "adc_bits") return std::stoi(v);  // validated by the run source
  return std::nullopt;
}
}  // namespace

ExportRunResult export_run(const ExportRunRequest& request) {
  if (request.file.empty()) throw RequestError("file", "a run database is required");
  if (request.format != "csv" && request.format != "legacy")
    throw RequestError("format", "must be csv or legacy, got '" + request.format + "'");
  if (request.out.empty()) throw RequestError("out", "an output path is required");
  if (request.adc_bits && (*request.adc_bits < 1 || *request.adc_bits > 31))
    throw RequestError("adc_bits", "must be 1..31, got " + std::to_string(*request.adc_bits));
  // Export copies what the run holds: no profile or test-bed judgement on the way out.
  io::SourceOptions so;
  so.adc_bits = 0;
  so.check_profile = false;
  auto src = io::open_run_source(request.file, so);
  const std::string file = request.file.string();
  io::SinkOptions sink_options;
  sink_options.adc_bits = request.adc_bits ? request.adc_bits : run_adc_bits(src->info());
  auto sink = io::make_sink(request.format + ":" + request.out.string(), sink_options);
  try {
    sink->open(src->layout(), src->info());
  } catch (const std::invalid_argument& e) {
    throw InputError(file, 0, "", "cannot export to the " + request.format + " format: " + e.what());
  }
  ExportRunResult r;
  Frame f;
  while (src->next(f)) {
    try {
      sink->write(f);
    } catch (const std::invalid_argument& e) {
      throw InputError(file, src->position_line(), "", std::string("cannot export this sample: ") + e.what());
    }
    ++r.samples;
  }
  if (r.samples == 0) throw InputError(file, 0, "", "the run holds no samples: nothing to export");
  sink->close();
  r.complete = io::verify_run(request.file).complete;
  r.format = request.format;
  r.out = sink->path();
  return r;
}

}  // namespace memsnav::app
