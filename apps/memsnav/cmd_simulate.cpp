// `memsnav simulate`: a recording of the digital twin of the 2007 test bed (docs/simulator.md), in the
// CSV recording format and/or the legacy folder layout, with the truth alongside (truth.csv).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "option_parse.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/csv_recording.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "sim_cli.hpp"

namespace simulate_command {
namespace {

namespace fs = std::filesystem;
using namespace memsnav;

struct SimArgs {
  std::string scenario;
  std::string testbed = "testbed-2007";
  std::vector<std::string> profiles;
  std::uint64_t seed = 1;
  std::uint64_t unit = 0;
  std::string out;
  std::string format = "csv";
  std::optional<std::uint64_t> samples;
  std::optional<double> duration_s;
  std::optional<double> preroll_s;
  std::string errors = "report";
  std::vector<std::string> enable, disable;
  std::string yaml;
  int substeps = 1;
  bool quiet = false;
};

void print_switches() {
  const auto all = sim::ErrorSwitches::all_on(), rep = sim::ErrorSwitches::report_2007();
  std::cout << "error source        report  all\n";
  for (const auto& n : sim::ErrorSwitches::names())
    std::cout << fmt::format("{:<20}{:<8}{}\n", n, rep.get(n) ? "on" : "off", all.get(n) ? "on" : "off");
  std::cout << "(--errors none turns every source off)\n";
}

/// Truth file: t_s plus the conventions' columns, then the 3-D and attitude extras.
class TruthWriter {
 public:
  TruthWriter(const fs::path& path, const RecordingInfo& info) : file_(path) {
    auto& o = file_.stream();
    o << "# memsnav-truth: 1\n# device: " << info.device << "\n# frame: n = local level, x initial forward, "
      << "y initial right, z down; heading and rate clockwise positive\n";
    o << "t_s,x_m,y_m,vx_mps,vy_mps,ax_mps2,ay_mps2,heading_deg,rate_dps,z_m,vz_mps,az_mps2,roll_deg,pitch_deg,"
         "still,temperature_K\n";
  }
  void write(std::int64_t t_ns, const sim::TruthState& s, double temp_K) {
    char buf[64];
    line_.clear();
    line_.append(buf, io::format_seconds(t_ns, buf));
    const double v[] = {s.p_nb_n.x(), s.p_nb_n.y(), s.v_nb_n.x(), s.v_nb_n.y(), s.a_nb_n.x(), s.a_nb_n.y(),
                        units::rad_to_deg(s.heading_rad), units::radps_to_dps(s.yaw_rate_radps), s.p_nb_n.z(),
                        s.v_nb_n.z(), s.a_nb_n.z(), units::rad_to_deg(s.roll_rad), units::rad_to_deg(s.pitch_rad)};
    for (double x : v) {
      line_ += ',';
      line_.append(buf, io::format_double(x, buf));
    }
    line_ += s.still ? ",1," : ",0,";
    line_.append(buf, io::format_double(temp_K, buf));
    line_ += '\n';
    file_.stream() << line_;
  }
  void close() { file_.commit(); }

 private:
  io::AtomicFile file_;
  std::string line_;
};

void simulate(const SimArgs& a) {
  if (a.errors == "list") {
    print_switches();
    return;
  }
  if (a.format != "csv" && a.format != "legacy" && a.format != "both")
    throw InputError("<command line>", 0, "format", "expected csv, legacy or both (got '" + a.format + "')");
  if (a.out.empty()) throw InputError("<command line>", 0, "out", "--out DIR is required");
  if (a.substeps < 1) throw InputError("<command line>", 0, "substeps", "must be >= 1");
  sim::SimConfig sc;
  sc.switches = cli::simcli::preset(a.errors);
  for (const auto& e : a.enable) cli::simcli::apply_switches(sc.switches, e, true);
  for (const auto& d : a.disable) cli::simcli::apply_switches(sc.switches, d, false);
  // Recordings hold integer ADC counts within range: the file formats cannot carry anything else.
  if (!sc.switches.adc_quantisation || !sc.switches.adc_clipping) {
    if (!a.quiet) std::cerr << "note: adc_quantisation and adc_clipping forced on (recordings hold ADC counts)\n";
    sc.switches.adc_quantisation = sc.switches.adc_clipping = true;
  }
  sc.seed = a.seed;
  sc.unit_index = a.unit;
  sc.params.filter_substeps = a.substeps;
  if (a.samples) sc.max_frames = static_cast<std::size_t>(*a.samples);
  std::string scen = a.scenario;
  if (!a.yaml.empty()) {
    if (!scen.empty() && scen != "script")
      throw InputError("<command line>", 0, "yaml", "give either a SCENARIO or --yaml FILE (or SCENARIO 'script')");
    scen = a.yaml;
  }
  if (scen.empty()) throw InputError("<command line>", 0, "scenario", "SCENARIO (or --yaml FILE) is required");
  double stationary_len = a.duration_s.value_or(120.0);
  if (!a.duration_s && a.samples.value_or(0) > 0) stationary_len = static_cast<double>(*a.samples) * 0.26;
  auto traj = cli::simcli::make_scenario(scen, a.preroll_s.value_or(-1.0), stationary_len);
  if (a.duration_s) sc.duration_s = *a.duration_s;
  else if (a.samples.value_or(0) > 0) sc.duration_s = std::max(traj->duration_s(), static_cast<double>(*a.samples) * 0.26);
  const sensor::TestBedConfig cfg = cli::simcli::load_config(a.testbed, a.profiles);

  RecordingInfo info;
  info.profile = cfg.name;
  info.device = "sim:" + traj->name() + " seed=" + std::to_string(a.seed);
  std::unique_ptr<sim::TestBedSimulator> simr;
  try {
    simr = std::make_unique<sim::TestBedSimulator>(cfg, traj, sc, info);
  } catch (const std::invalid_argument& e) {
    throw InputError("<command line>", 0, "", e.what());
  }

  const fs::path dir(a.out);
  fs::create_directories(dir);
  const bool csv = a.format != "legacy", legacy = a.format != "csv";
  std::optional<io::CsvRecordingWriter> cw;
  std::optional<io::LegacyFolderWriter> lw;
  if (csv) cw.emplace(dir / "recording.csv", simr->layout(), simr->info(), cfg.adc.bits);
  if (legacy) lw.emplace(dir, cfg.adc.bits);
  TruthWriter tw(dir / "truth.csv", simr->info());

  const std::size_t ncal = cfg.calibration_points > 0 ? static_cast<std::size_t>(cfg.calibration_points) : 50;
  double cal_sum[3] = {0.0, 0.0, 0.0};
  std::size_t n = 0;
  const std::size_t expect = sc.max_frames >= 0
                                 ? static_cast<std::size_t>(sc.max_frames)
                                 : sim::expected_frames(sc.duration_s >= 0 ? sc.duration_s : traj->duration_s(),
                                                        sc.timing.mean_interval_s);
  const std::size_t every = std::max<std::size_t>(expect / 10, 100000);
  Frame f;
  while (simr->next(f)) {
    if (cw) cw->write(f);
    if (lw) lw->push(f.t_ns, static_cast<std::int64_t>(f.value[0]), static_cast<std::int64_t>(f.value[1]),
                     static_cast<std::int64_t>(f.value[2]));
    tw.write(f.t_ns, simr->truth(), simr->temperature_K());
    if (n < ncal)
      for (int c = 0; c < 3; ++c) cal_sum[c] += f.value[static_cast<std::size_t>(c)];
    ++n;
    if (n == ncal && lw) {
      // What the report's software stored after step 1: the mean of the first N points, in volts.
      // Counts -> V through the one conversion (nav::to_volts) with the test bed's ADC.
      nav::FrontEnd fe;
      fe.adc_bits = cfg.adc.bits;
      fe.vref_V = cfg.adc.vref_V;
      const auto mean_V = [&](int c) { return nav::to_volts(Unit::counts, cal_sum[c] / static_cast<double>(ncal), fe); };
      lw->set_bias({mean_V(0), mean_V(1), mean_V(2)});
    }
    if (!a.quiet && n % every == 0) std::cerr << fmt::format("simulate: {} frames ({:.0f} %)\n", n, 100.0 * static_cast<double>(n) / static_cast<double>(std::max<std::size_t>(expect, 1)));
  }
  if (n == 0) throw InputError("<command line>", 0, "samples", "nothing to write (0 frames)");
  if (cw) cw->close();
  if (lw) lw->close();
  tw.close();
  const double dur = ns_to_seconds(f.t_ns);
  std::cout << fmt::format("simulated {} frames of {} channels over {:.3f} s (scenario {}, seed {}, unit {})\n", n,
                           simr->layout().size(), dur, traj->name(), a.seed, a.unit);
  for (const auto& [k, v] : simr->info().extra)
    if (k == "sim_errors") std::cout << "errors: " << v << "\n";
  if (cw) std::cout << "wrote " << (dir / "recording.csv").string() << "\n";
  if (lw) std::cout << "wrote legacy folder " << dir.string() << " (timing.txt, accelx.txt, accely.txt, gyro.txt, cal.txt)\n";
  std::cout << "wrote " << (dir / "truth.csv").string() << "\n";
  const sim::TruthState& e = simr->truth();
  std::cout << fmt::format("truth at end: x = {:.4f} m, y = {:.4f} m, heading = {:.3f} deg\n", e.p_nb_n.x(),
                           e.p_nb_n.y(), units::rad_to_deg(e.heading_rad));
}

const memsnav::cli::Registrar reg{"simulate", [](CLI::App& root) {
  auto a = std::make_shared<SimArgs>();
  auto* c = root.add_subcommand("simulate", "Simulate a test-bed recording (digital twin of the 2007 test bed)");
  std::string names;
  for (const auto& n : sim::scenario_names()) names += (names.empty() ? "" : " | ") + n;
  c->add_option("SCENARIO", a->scenario, names + " | FILE.yaml (scripted path)");
  c->add_option("--testbed", a->testbed, "Test-bed profile name or path (default testbed-2007)");
  c->add_option("--profile", a->profiles,
                "Sensor profile replacing the test bed's accelerometer or gyroscope (e.g. adxrs300), or a test-bed "
                "profile; repeatable");
  c->add_option("--seed", a->seed, "Seed of every random stream (default 1)");
  c->add_option("--unit", a->unit, "Unit index: which simulated physical board (default 0)");
  c->add_option("--out", a->out, "Output folder (created): recording.csv and/or the legacy files, and truth.csv")
      ->required();
  c->add_option("--format", a->format, "csv | legacy | both (default csv)");
  c->add_option("--samples", a->samples, "Stop after N frames (default: end of the scenario)");
  c->add_option("--duration-s", a->duration_s,
                "Record T seconds, s (stationary: its length, default 120 s; others: rest after the end)")
      ->check(cli::at_least(0.0, "s"));
  c->add_option("--preroll-s", a->preroll_s, "Still time before the motion, s (default 20 s; walk 20 s)")
      ->check(cli::at_least(0.0, "s"));
  c->add_option("--errors", a->errors, "Error preset: report (default) | all | none | list (print the switches)");
  c->add_option("--enable", a->enable, "Turn error sources on (comma list; see --errors list); repeatable");
  c->add_option("--disable", a->disable, "Turn error sources off (comma list); repeatable");
  c->add_option("--yaml", a->yaml, "Scripted path file (segments: move, turn, wait; see scenarios/*.yaml)");
  c->add_option("--substeps", a->substeps, "RC-filter sub-steps per sample interval (default 1)")
      ->check(cli::at_least(1.0, ""));
  c->add_flag("--quiet", a->quiet, "No progress or notes on stderr");
  c->callback([a] { simulate(*a); });
}};

}  // namespace
}  // namespace simulate_command
