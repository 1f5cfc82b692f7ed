#pragma once
// The run-store jobs: verify a run (integrity, schema, ordered samples, counts; docs/run-store.md) and
// export a run to a CSV recording or a legacy folder through the existing sinks (io/sink.hpp).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "memsnav/app/request.hpp"
#include "memsnav/io/run_store.hpp"

namespace memsnav::app {

struct VerifyRunRequest {
  std::filesystem::path file;  ///< the run database
};

struct VerifyRunResult {
  io::RunSummary summary;  ///< ok, samples, complete, problem, time span, events, meta, timing
  std::filesystem::path file;
};

/// RequestError "file" when no file is given; InputError when it does not exist. A damaged file is not
/// an error here: summary.ok = false and summary.problem say what is wrong.
VerifyRunResult verify_run(const VerifyRunRequest& request);

struct ExportRunRequest {
  std::filesystem::path file;  ///< the run database
  std::string format;          ///< "csv" (the project's CSV recording) or "legacy" (the report's folder)
  std::filesystem::path out;   ///< output file (csv) or folder (legacy); written atomically by the sink
  std::optional<int> adc_bits; ///< ADC bits, 1..31, for the counts check of the output (default: the
                               ///< run's "adc_bits", else 10 for legacy and unchecked for csv)
};

struct ExportRunResult {
  std::uint64_t samples = 0;   ///< samples exported
  bool complete = false;       ///< the run was closed normally (false: exported what was committed)
  std::string format;
  std::filesystem::path out;
};

/// RequestError naming the field (file, format, out, adc_bits) for a request that cannot be carried out;
/// InputError for a file that is not a readable run, for a run the format cannot hold (legacy needs the
/// counts channels acc_x_counts, acc_y_counts, gyro_z_counts) and for a run without samples.
ExportRunResult export_run(const ExportRunRequest& request);

}  // namespace memsnav::app
