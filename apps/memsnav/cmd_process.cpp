// `memsnav process SOURCE`: a navigator (default: the report's five-step pipeline, sections 5.2.1-5.2.5) on
// a legacy folder (timing.txt, accelx.txt, accely.txt, gyro.txt, cal.txt), or on any source spec through
// the conversion stage (trajectory.csv). The job is app::process;
// this file parses options, calls it and prints. Equations and file formats: docs/pipeline.md.
#include <fmt/core.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "command.hpp"
#include "memsnav/io/clip_json.hpp"
#include "memsnav/app/process.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/navigator.hpp"
#include "option_parse.hpp"
#include "request_errors.hpp"

namespace process_command {
namespace {

struct ProcessArgs {
  std::string dir;
  std::string out;
  bool json = false;
  double threshold_mps2 = 0.0;
  std::size_t calibrate_first = 0;
  int bits = 10;
  double vref_V = 5.0;
  double acc_sf_V_per_g = 1.0;
  double gyro_sf_V_per_dps = 0.0125;
  bool no_intermediates = false;
  std::optional<memsnav::TimeAxisOptions::Duplicates> time_policy;
  std::string testbed;
  std::string method = "legacy";
  // Set when the option was given explicitly (it then overrides the test bed's value).
  bool has_bits = false, has_vref = false, has_acc_sf = false, has_gyro_sf = false;
};

std::string num(double v) {
  char buf[40];
  return std::string(buf, memsnav::io::format_double(v, buf));
}

void run(const ProcessArgs& a) {
  namespace app = memsnav::app;
  namespace io = memsnav::io;
  app::ProcessRequest q;
  q.dir = a.dir;
  if (!a.out.empty()) q.out = a.out;
  q.method = a.method;
  q.testbed = a.testbed;
  // Without a test bed the report's defaults are the options' defaults; with one, only options given.
  if (a.testbed.empty() || a.has_bits) q.adc_bits = a.bits;
  if (a.testbed.empty() || a.has_vref) q.vref_V = a.vref_V;
  if (a.testbed.empty() || a.has_acc_sf) q.acc_sf_V_per_g = a.acc_sf_V_per_g;
  if (a.testbed.empty() || a.has_gyro_sf) q.gyro_sf_V_per_dps = a.gyro_sf_V_per_dps;
  q.threshold_mps2 = a.threshold_mps2;
  q.calibrate_first = a.calibrate_first;
  q.write_outputs = !a.no_intermediates;
  q.time_policy = a.time_policy;
  const app::ProcessResult r = memsnav::cli::run_request(
      {{"method", "--method"}, {"adc_bits", "--bits"}, {"vref_V", "--vref"}, {"acc_sf_V_per_g", "--acc-sf"},
       {"gyro_sf_V_per_dps", "--gyro-sf"}, {"threshold_mps2", "--threshold"}, {"out", "--out"}},
      [&] { return app::process(q); });
  if (a.json) {
    fmt::print("{{\"method\": \"{}\", \"x_m\": {}, \"y_m\": {}, \"heading_deg\": {}, \"samples\": {}, \"clipped\": {}}}\n",
               r.method, num(r.x_m), num(r.y_m), num(r.heading_deg), r.samples, io::clip_json(r.clipped).dump());
    return;
  }
  const char* from = r.bias_source == io::BiasSource::cal_file        ? "cal.txt"
                     : r.bias_source == io::BiasSource::first_samples ? "first samples"
                                                                      : "given";
  fmt::print("Bias ({}): accel X = {:.6f} V, accel Y = {:.6f} V, gyro = {:.6f} V\n", from, r.bias.acc_x_V,
             r.bias.acc_y_V, r.bias.gyro_V);
  if (!r.files.empty()) {
    if (r.files.front() != app::kTrajectoryFile) fmt::print("Intermediate files written to {}\n", r.out_dir.string());
    else fmt::print("Trajectory written to {}\n", (r.out_dir / app::kTrajectoryFile).string());
  }
  fmt::print("Final position: X = {:.6g} m, Y = {:.6g} m, heading = {:.2f} deg ({} samples{})\n", r.x_m, r.y_m,
             r.heading_deg, r.samples, r.method == "legacy" ? "" : ", method " + r.method);
  // A clipped count is not a measurement: say so beside the result it may have spoiled.
  if (r.clipped.any()) fmt::print("Warning: {}\n", r.clipped.describe());
}

const memsnav::cli::Registrar reg{"process", [](CLI::App& root) {
  auto args = std::make_shared<ProcessArgs>();
  auto* cmd = root.add_subcommand(
      "process",
      "The report's five-step pipeline on a legacy folder (timing.txt in s; accelx.txt, accely.txt, gyro.txt in\n"
      "raw ADC counts; cal.txt = bias of accel X, accel Y, gyro in V). Writes accelxcal/accelycal/gyrocal.txt\n"
      "(V per sample), positionx/positiony.txt (m per interval), positiong.txt (deg per interval) and\n"
      "xposition/yposition.txt (m per interval); prints the final position in m. See docs/pipeline.md.");
  cmd->add_option("SOURCE", args->dir,
                  "Legacy folder to process, or any recording with acc x, acc y and gyro z (source spec: csv:FILE, "
                  "FILE, mpu6050:FILE, sim:SCENARIO; needs --out; bias from the first --calibrate-first N samples, "
                  "default 50)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            // A path must exist (usage error otherwise); "scheme:..." specs are checked when opened.
            std::error_code ec;
            if (std::filesystem::exists(v, ec)) return {};
            const auto colon = v.find(':');
            const auto schemes = memsnav::io::source_schemes();
            if (colon != std::string::npos &&
                std::find(schemes.begin(), schemes.end(), v.substr(0, colon)) != schemes.end())
              return {};
            return "no such file or folder: " + v;
          },
          "SOURCE"));
  cmd->add_option("--out", args->out, "Write the output files here instead of DIR (created if needed)");
  cmd->add_option("--method", args->method,
                  "Navigator: " + memsnav::nav::navigator_list() +
                      "; default legacy (the report's pipeline and its eight intermediate files); any other\n"
                      "method writes its track as trajectory.csv (t_s,x_m,y_m,z_m,yaw_deg)");
  cmd->add_flag("--json", args->json,
                "Print one JSON object {\"method\", \"x_m\", \"y_m\", \"heading_deg\", \"samples\"} on stdout instead of text");
  cmd->add_option("--threshold", args->threshold_mps2,
                  "Zero accelerations with |a| below this, m/s^2 (report 5.2.4 used 0.15); default 0 = off")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--calibrate-first", args->calibrate_first,
                  "Take the bias (V) from the mean of the first N samples of each channel instead of cal.txt "
                  "(the report averaged 50); default 0 = read cal.txt")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--bits", args->bits, "ADC resolution, bits (counts 0 .. 2^bits-1); default 10")
      ->check(CLI::Range(1, 31));
  cmd->add_option("--vref", args->vref_V, "ADC full scale, V; default 5")->check(CLI::PositiveNumber);
  cmd->add_option("--acc-sf", args->acc_sf_V_per_g, "Accelerometer sensitivity, V/g (ADXL203: 1.000); default 1")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--gyro-sf", args->gyro_sf_V_per_dps,
                  "Gyro sensitivity, V/(deg/s) (ADXRS150: 0.0125); default 0.0125")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--testbed", args->testbed,
                  "Test-bed profile (name in profiles/ or path, e.g. testbed-2007): ADC bits, vref and typical "
                  "sensitivities; --bits/--vref/--acc-sf/--gyro-sf given explicitly override it");
  cmd->add_flag("--no-intermediates", args->no_intermediates, "Only compute the final position; write no files");
  memsnav::cli::add_time_policy_option(*cmd, args->time_policy);
  auto* bits = cmd->get_option("--bits");
  auto* vref = cmd->get_option("--vref");
  auto* acc = cmd->get_option("--acc-sf");
  auto* gyro = cmd->get_option("--gyro-sf");
  cmd->callback([args, bits, vref, acc, gyro] {
    args->has_bits = bits->count() > 0;
    args->has_vref = vref->count() > 0;
    args->has_acc_sf = acc->count() > 0;
    args->has_gyro_sf = gyro->count() > 0;
    run(*args);
  });
}};

}  // namespace
}  // namespace process_command
