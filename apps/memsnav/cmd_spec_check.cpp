// `memsnav spec-check`: datasheet compliance table (docs/spec-check.md). Either a measurements YAML
// of already-measured voltages (--measurements, e.g. data/report-2007/spec-measurements.yaml) or test-bed
// recordings (--testbed with --zero-g, --plus-g, --minus-g, --still, --rate-table, --self-test, --temp-sweep).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/speccheck_measurements.hpp"
#include "memsnav/io/speccheck_recordings.hpp"

namespace {

struct Opts {
  std::vector<std::string> profiles;
  std::string measurements;
  std::string testbed;
  memsnav::io::RecordingInputs rec;
  std::string band;
  bool json = false;
  std::string out;
  std::string plot;
};

// Each check with both limits on one scale: u = (measured - typ) / (limit - typ) on the side it lies,
// so the limits sit at -1 and +1 whatever the unit. x = the line number of the table.
void write_figure(const std::string& path, const std::vector<memsnav::speccheck::CheckLine>& lines, const std::string& what) {
  using namespace memsnav;
  io::PlotSpec p;
  p.title = "spec-check: each measurement between its datasheet limits (" + what + ")";
  p.xlabel = "check number (as in the table)";
  p.ylabel = "position in the limits: -1 = min, 0 = typ, +1 = max (1)";
  p.key = "bottom left";
  io::PlotSeries pass{"PASS", {}, {}, "yerrorbars", {}, {}, "pt 7 ps 1.2 lc rgb '#2ca02c'"};
  io::PlotSeries fail{"FAIL", {}, {}, "yerrorbars", {}, {}, "pt 5 ps 1.4 lc rgb '#d62728'"};
  double xmax = 1.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    if (!l.limits.has_min() || !l.limits.has_max() || l.verdict == speccheck::Verdict::info) continue;
    double lo = std::min(l.limits.min, l.limits.max), hi = std::max(l.limits.min, l.limits.max);
    const double typ = l.limits.has_typ() ? l.limits.typ : 0.5 * (lo + hi);
    auto u = [&](double v) { return v >= typ ? (v - typ) / (hi - typ) : (v - typ) / (typ - lo); };
    const double c = std::isnan(l.confidence) ? 0.0 : l.confidence;
    auto& s = l.verdict == speccheck::Verdict::fail ? fail : pass;
    s.x.push_back(static_cast<double>(i + 1));
    s.y.push_back(u(l.measured));
    s.ylo.push_back(u(l.measured - c));
    s.yhi.push_back(u(l.measured + c));
    xmax = static_cast<double>(i + 1);
    if (l.verdict == speccheck::Verdict::fail) fail.title += " #" + std::to_string(i + 1);
  }
  double ymin = -1.0, ymax = 1.0;
  for (const auto* s : {&pass, &fail})
    for (std::size_t i = 0; i < s->y.size(); ++i) {
      ymin = std::min(ymin, s->ylo[i]);
      ymax = std::max(ymax, s->yhi[i]);
    }
  // Invisible points widen the y range so nothing sits on the frame and the key has room below.
  p.series.push_back({"", {0.0, 0.0}, {ymin - 0.3 * (ymax - ymin), ymax + 0.1 * (ymax - ymin)}, "points", {}, {}, "ps 0"});
  p.series.push_back({"datasheet min / max", {0.0, xmax + 1.0}, {-1.0, -1.0}, "lines", {}, {}, "lw 2 dt 2 lc rgb '#555555'"});
  p.series.push_back({"", {0.0, xmax + 1.0}, {1.0, 1.0}, "lines", {}, {}, "lw 2 dt 2 lc rgb '#555555'"});
  p.series.push_back({"typ", {0.0, xmax + 1.0}, {0.0, 0.0}, "lines", {}, {}, "lw 1 lc rgb '#aaaaaa'"});
  if (!pass.x.empty()) p.series.push_back(pass);
  if (!fail.x.empty()) p.series.push_back(fail);
  io::write_plot(path, p);
}

void run(const Opts& o) {
  using namespace memsnav;
  std::optional<sensor::AnalogSensorProfile> accel, gyro;
  auto take_profile = [&](const std::string& name) {
    const std::string type = io::profile_type(name);
    if (type == "accelerometer") accel = io::load_profile(name);
    else if (type == "gyroscope") gyro = io::load_profile(name);
    else if (type == "testbed") {
      const auto tb = io::load_testbed(name);
      accel = tb.accelerometer;
      gyro = tb.gyroscope;
    } else {
      throw InputError(name, 0, "type", "not a sensor profile or test bed: '" + type + "'");
    }
  };
  speccheck::SpecMeasurements m;
  if (!o.measurements.empty()) {
    if (!o.testbed.empty()) throw InputError("<command line>", 0, "--testbed", "use either --measurements or --testbed");
    const auto f = io::load_spec_measurements(o.measurements);
    m = f.measurements;
    // Profiles named in the file first; --profile overrides.
    if (!f.accelerometer_profile.empty()) accel = io::load_profile(f.accelerometer_profile);
    if (!f.gyroscope_profile.empty()) gyro = io::load_profile(f.gyroscope_profile);
    for (const auto& p : o.profiles) take_profile(p);
  } else {
    if (o.testbed.empty())
      throw InputError("<command line>", 0, "--measurements", "give --measurements FILE or --testbed NAME with recordings");
    const auto tb = io::load_testbed(o.testbed);
    accel = tb.accelerometer;
    gyro = tb.gyroscope;
    for (const auto& p : o.profiles) take_profile(p);
    io::RecordingInputs rec = o.rec;
    m = io::measure_from_recordings(tb, rec, [](const std::string& msg) { std::cerr << "spec-check: " << msg << "\n"; });
  }
  std::vector<speccheck::CheckLine> lines;
  try {
    lines = speccheck::evaluate(m, accel ? &*accel : nullptr, gyro ? &*gyro : nullptr);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.measurements.empty() ? "<recordings>" : o.measurements, 0, "", e.what());
  }
  const std::string text = o.json ? io::spec_to_json(lines).dump(2) + "\n" : io::format_spec_table(lines);
  if (!o.plot.empty()) {
    write_figure(o.plot, lines, o.measurements.empty() ? "recordings" : std::filesystem::path(o.measurements).filename().string());
    std::cerr << "spec-check: wrote " << o.plot << "\n";
  }
  if (!o.out.empty()) io::write_file_atomic(o.out, text);
  else std::cout << text;
  const auto s = speccheck::summarize(lines);
  if (lines.empty()) throw InputError("<input>", 0, "", "no measurement to check");
  cli::set_exit_code(s.fail == 0 ? cli::kExitOk : cli::kExitFailure);
}

const memsnav::cli::Registrar reg{"spec-check", [](CLI::App& root) {
  auto o = std::make_shared<Opts>();
  auto* cmd = root.add_subcommand("spec-check",
                                  "Datasheet compliance: measured value +- 95 % confidence vs datasheet min/typ/max, "
                                  "PASS/FAIL/INFO per check (exit 0 all pass, 1 any FAIL)");
  cmd->add_option("--profile", o->profiles,
                  "Sensor profile or test bed (name in profiles/ or path); repeatable; overrides the measurement "
                  "file's profiles");
  cmd->add_option("--measurements", o->measurements,
                  "YAML of already-measured voltages (e.g. data/report-2007/spec-measurements.yaml)");
  cmd->add_option("--testbed", o->testbed, "Test-bed profile for recordings mode (e.g. testbed-2007): ADC, sensors, filters");
  cmd->add_option("--zero-g", o->rec.zero_g, "Still, level recording (counts): zero-g bias of acc_x/acc_y; also the "
                                             "gyro null and noise when --still is not given");
  cmd->add_option("--plus-g", o->rec.plus_g, "[x=|y=]FILE: recording with that axis at +1 g (axis detected when omitted); repeatable");
  cmd->add_option("--minus-g", o->rec.minus_g, "[x=|y=]FILE: recording with that axis at -1 g; repeatable");
  cmd->add_option("--still", o->rec.still, "Still recording for the gyro null and noise densities (default: --zero-g)");
  cmd->add_option("--rate-table", o->rec.rate_table,
                  "DPS=FILE: recording at a constant rate DPS (deg/s, clockwise positive); repeatable");
  cmd->add_option("--self-test", o->rec.self_test, "PIN=LOWFILE,HIGHFILE: self-test pin ST (accelerometer) or ST1/ST2 "
                                                   "(gyro) low and high; repeatable");
  cmd->add_option("--temp-sweep", o->rec.temp_sweep,
                  "Still recording over a temperature change with gyro_temp_counts: tempcos of every channel");
  cmd->add_option("--noise-band", o->band, "Noise-density band F1,F2 in Hz (default 0.01..0.1 x sample rate)");
  cmd->add_option("--supply", o->rec.supply_V, "Supply voltage during the recordings, V (default: the test bed's)");
  cmd->add_flag("--json", o->json, "Write JSON instead of the table");
  cmd->add_option("--plot", o->plot, "Figure (.png/.svg): every check with both limits, scaled so min/typ/max = -1/0/+1");
  cmd->add_option("--out", o->out, "Write the table/JSON to this file (atomically) instead of stdout");
  cmd->callback([o] {
    if (!o->band.empty()) o->rec.noise_band = memsnav::io::parse_band(o->band, "--noise-band");
    run(*o);
  });
}};

}  // namespace
