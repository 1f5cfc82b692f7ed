// `memsnav export RUN.db --format csv|legacy --out PATH`: a run's samples as the project's CSV recording
// or as the report's legacy folder, through the existing sinks (app::export_run, docs/run-store.md).
#include <fmt/core.h>

#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "memsnav/app/run_store_jobs.hpp"
#include "request_errors.hpp"

namespace export_command {
namespace {

struct ExportArgs {
  std::string file;
  std::string format;
  std::string out;
  std::optional<int> adc_bits;
};

const memsnav::cli::Registrar reg{"export", [](CLI::App& root) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = root.add_subcommand(
      "export",
      "Write a run's samples as a CSV recording (csv: t_s and every channel, metadata as '# key: value') or as\n"
      "the report's legacy folder (legacy: timing.txt, accelx.txt, accely.txt, gyro.txt; needs the channels\n"
      "acc_x_counts, acc_y_counts, gyro_z_counts). An incomplete run exports what was committed.\n"
      "See docs/run-store.md.");
  cmd->add_option("RUN", args->file, "Run database (.db)")->required();
  cmd->add_option("--format", args->format, "csv or legacy")->required()->check(CLI::IsMember({"csv", "legacy"}));
  cmd->add_option("--out", args->out, "Output CSV file (csv) or folder (legacy); written atomically")->required();
  cmd->add_option("--adc-bits", args->adc_bits,
                  "ADC bits for the counts check of the output; default the run's adc_bits (legacy: else 10)")
      ->check(CLI::Range(1, 31));
  cmd->callback([args] {
    memsnav::app::ExportRunRequest q;
    q.file = args->file;
    q.format = args->format;
    q.out = args->out;
    q.adc_bits = args->adc_bits;
    const auto r = memsnav::cli::run_request({{"file", "RUN"}}, [&] { return memsnav::app::export_run(q); });
    fmt::print("exported {} samples to {} ({})\n", r.samples, r.out.string(), r.format);
    if (!r.complete) fmt::print("note: the run is incomplete (the recorder did not close it): exported what was committed\n");
  });
}};

}  // namespace
}  // namespace export_command
