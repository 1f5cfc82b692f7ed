// `memsnav process DIR`: the report's five-step pipeline (sections 5.2.1-5.2.5) on a legacy folder
// (timing.txt, accelx.txt, accely.txt, gyro.txt, cal.txt). Equations and file formats: docs/pipeline.md.
#include <fmt/core.h>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/legacy/pipeline.hpp"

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
  std::string testbed;
  // Set when the option was given explicitly (it then overrides the test bed's value).
  bool has_bits = false, has_vref = false, has_acc_sf = false, has_gyro_sf = false;
};

std::string num(double v) {
  char buf[40];
  return std::string(buf, memsnav::io::format_double(v, buf));
}

void run(const ProcessArgs& a) {
  namespace io = memsnav::io;
  io::LegacyProcessOptions o;
  if (!a.testbed.empty()) {
    const auto tb = io::load_testbed(a.testbed);
    try {
      o.params = memsnav::legacy::params_from_testbed(tb);
    } catch (const std::invalid_argument& e) {
      throw memsnav::InputError(tb.source_file, 0, "", e.what());
    }
  }
  if (a.testbed.empty() || a.has_bits) o.params.adc_bits = a.bits;
  if (a.testbed.empty() || a.has_vref) o.params.vref_V = a.vref_V;
  if (a.testbed.empty() || a.has_acc_sf) o.params.acc_x_sf_V_per_g = o.params.acc_y_sf_V_per_g = a.acc_sf_V_per_g;
  if (a.testbed.empty() || a.has_gyro_sf) o.params.gyro_sf_V_per_dps = a.gyro_sf_V_per_dps;
  o.params.threshold_mps2 = a.threshold_mps2;
  o.calibrate_first = a.calibrate_first;
  o.write_intermediates = !a.no_intermediates;
  const std::filesystem::path out = a.out.empty() ? std::filesystem::path(a.dir) : std::filesystem::path(a.out);
  memsnav::legacy::Bias bias;
  io::BiasSource src{};
  const memsnav::legacy::Result r = io::process_legacy_folder(a.dir, out, o, &bias, &src);
  if (a.json) {
    fmt::print("{{\"x_m\": {}, \"y_m\": {}, \"heading_deg\": {}, \"samples\": {}}}\n", num(r.x_m), num(r.y_m),
               num(r.heading_deg), r.samples);
    return;
  }
  const char* from = src == io::BiasSource::cal_file ? "cal.txt"
                     : src == io::BiasSource::first_samples ? "first samples"
                                                            : "given";
  fmt::print("Bias ({}): accel X = {:.6f} V, accel Y = {:.6f} V, gyro = {:.6f} V\n", from, bias.acc_x_V,
             bias.acc_y_V, bias.gyro_V);
  if (o.write_intermediates) fmt::print("Intermediate files written to {}\n", out.string());
  fmt::print("Final position: X = {:.6g} m, Y = {:.6g} m, heading = {:.2f} deg ({} samples)\n", r.x_m, r.y_m,
             r.heading_deg, r.samples);
}

const memsnav::cli::Registrar reg{"process", [](CLI::App& root) {
  auto args = std::make_shared<ProcessArgs>();
  auto* cmd = root.add_subcommand(
      "process",
      "The report's five-step pipeline on a legacy folder (timing.txt in s; accelx.txt, accely.txt, gyro.txt in\n"
      "raw ADC counts; cal.txt = bias of accel X, accel Y, gyro in V). Writes accelxcal/accelycal/gyrocal.txt\n"
      "(V per sample), positionx/positiony.txt (m per interval), positiong.txt (deg per interval) and\n"
      "xposition/yposition.txt (m per interval); prints the final position in m. See docs/pipeline.md.");
  cmd->add_option("DIR", args->dir, "Legacy folder to process")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->out, "Write the intermediate files here instead of DIR (created if needed)");
  cmd->add_flag("--json", args->json,
                "Print one JSON object {\"x_m\", \"y_m\", \"heading_deg\", \"samples\"} on stdout instead of text");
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
