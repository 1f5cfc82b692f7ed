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
#include "memsnav/app/spec_check.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/clip_json.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/speccheck_measurements.hpp"
#include "option_parse.hpp"
#include "request_errors.hpp"

namespace spec_check_command {
namespace {

// The recordings as given on the command line ("[x=|y=]FILE", "DPS=FILE", "PIN=LOW,HIGH").
struct RecordingArgs {
  std::string zero_g, still, temp_sweep;
  std::vector<std::string> plus_g, minus_g, rate_table, self_test;
  std::optional<double> supply_V;
  std::optional<memsnav::TimeAxisOptions::Duplicates> time_policy;
};

struct Opts {
  std::vector<std::string> profiles;
  std::string measurements;
  std::string testbed;
  RecordingArgs rec;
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

const memsnav::cli::OptionNames kOptions = {
    {"profiles", "--profile"}, {"measurements", "--measurements"}, {"testbed", "--testbed"},
    {"zero_g", "--zero-g"},    {"plus_g", "--plus-g"},             {"minus_g", "--minus-g"},
    {"still", "--still"},      {"rate_table", "--rate-table"},     {"self_test", "--self-test"},
    {"temp_sweep", "--temp-sweep"}, {"noise_band_hz", "--noise-band"}, {"supply_V", "--supply"}};

std::vector<memsnav::app::OneGFile> one_g_files(const std::vector<std::string>& args, const std::string& option) {
  using memsnav::app::OneGFile;
  std::vector<OneGFile> out;
  for (const auto& a : args) {
    auto [axis, file] = memsnav::cli::split_key_option(a, option, false);
    OneGFile f;
    f.file = file;
    if (axis == "x") f.axis = OneGFile::Axis::x;
    else if (axis == "y") f.axis = OneGFile::Axis::y;
    else if (!axis.empty()) throw CLI::ValidationError(option, "axis must be x or y, got '" + axis + "'");
    out.push_back(f);
  }
  return out;
}

memsnav::app::SpecCheckRequest request(const Opts& o) {
  using namespace memsnav;
  app::SpecCheckRequest q;
  q.profiles = o.profiles;
  q.measurements = o.measurements;
  q.testbed = o.testbed;
  q.zero_g = o.rec.zero_g;
  q.still = o.rec.still;
  q.temp_sweep = o.rec.temp_sweep;
  q.supply_V = o.rec.supply_V;
  q.time_policy = o.rec.time_policy;
  q.plus_g = one_g_files(o.rec.plus_g, "--plus-g");
  q.minus_g = one_g_files(o.rec.minus_g, "--minus-g");
  for (const auto& a : o.rec.rate_table) {
    auto [rate, file] = cli::split_key_option(a, "--rate-table", true, "DPS=FILE");
    std::size_t pos = 0;
    double dps = 0.0;
    try {
      dps = std::stod(rate, &pos);
    } catch (const std::exception&) {
      pos = 0;
    }
    if (rate.empty() || pos != rate.size()) throw CLI::ValidationError("--rate-table", "'" + rate + "' is not a rate in deg/s");
    q.rate_table.push_back({dps, file});
  }
  for (const auto& a : o.rec.self_test) {
    auto [pin, files] = cli::split_key_option(a, "--self-test", true, "PIN=LOWFILE,HIGHFILE");
    const auto c = files.find(',');
    if (c == std::string::npos) throw CLI::ValidationError("--self-test", "expected PIN=LOWFILE,HIGHFILE");
    q.self_test.push_back({pin, files.substr(0, c), files.substr(c + 1)});
  }
  if (!o.band.empty()) q.noise_band_hz = cli::parse_band_option(o.band, "--noise-band");
  q.progress = [](const std::string& msg, std::uint64_t, std::uint64_t) { std::cerr << "spec-check: " << msg << "\n"; };
  return q;
}

// The clipped samples of the recordings read (recordings mode): a "clipped_samples" total and, per
// recording, the ClipSummary object every --json output carries (io/clip_json.hpp).
void add_clips_json(nlohmann::json& j, const std::vector<memsnav::app::RecordingClips>& recs) {
  std::size_t total = 0;
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& rc : recs) {
    total += rc.clipped.samples;
    arr.push_back({{"file", rc.file}, {"clipped", memsnav::io::clip_json(rc.clipped)}});
  }
  j["clipped_samples"] = total;
  j["recordings"] = arr;
}

// The same as text below the table: a warning per recording with clipped samples, else one line.
std::string clips_text(const std::vector<memsnav::app::RecordingClips>& recs) {
  std::string s;
  std::size_t samples = 0;
  for (const auto& rc : recs) {
    samples += rc.clipped.total;
    if (rc.clipped.any()) s += "Warning: " + rc.file + ": " + rc.clipped.describe() + "\n";
  }
  if (s.empty())
    s = "Clipped samples: none (" + std::to_string(samples) + " samples in " + std::to_string(recs.size()) +
        " recording(s))\n";
  return s;
}

void run(const Opts& o) {
  using namespace memsnav;
  const app::SpecCheckResult r = cli::run_request(kOptions, [&] { return app::spec_check(request(o)); });
  std::string text;
  const bool recordings = o.measurements.empty();
  if (o.json) {
    auto j = io::spec_to_json(r.lines);
    if (recordings) add_clips_json(j, r.recordings);
    text = j.dump(2) + "\n";
  } else {
    text = io::format_spec_table(r.lines);
    if (recordings) text += clips_text(r.recordings);
  }
  if (!o.plot.empty()) {
    write_figure(o.plot, r.lines, r.source);
    std::cerr << "spec-check: wrote " << o.plot << "\n";
  }
  if (!o.out.empty()) io::write_file_atomic(o.out, text);
  else std::cout << text;
  cli::set_exit_code(r.summary.fail == 0 ? cli::kExitOk : cli::kExitFailure);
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
  memsnav::cli::add_time_policy_option(*cmd, o->rec.time_policy);
  cmd->add_flag("--json", o->json, "Write JSON instead of the table");
  cmd->add_option("--plot", o->plot, "Figure (.png/.svg): every check with both limits, scaled so min/typ/max = -1/0/+1");
  cmd->add_option("--out", o->out, "Write the table/JSON to this file (atomically) instead of stdout");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
}  // namespace spec_check_command
