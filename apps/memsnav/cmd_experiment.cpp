// `memsnav experiment NAME`: the report's test plan (section 6) as seeded Monte Carlo experiments over
// simulated units, printed beside the report's published tables (data/report-2007), optionally as JSON
// and figures. See docs/experiments.md.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/experiment/monte_carlo.hpp"
#include "memsnav/io/experiment_report.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace {

struct Args {
  std::string name;
  std::size_t runs = 100;
  std::uint64_t seed = 1;
  std::string method;
  std::string profile = "testbed-2007";
  std::string initial_profile = "testbed-2007-initial";
  bool json = false;
  std::string plots;
  std::string format = "png";
  std::size_t traces = 5;
  std::string report_dir;
  std::string errors = "report";
  std::vector<std::string> switches;
  double spike_probability = -1.0;
};

const std::vector<std::string>& ex_names() { return memsnav::experiment::method_names(); }

void run(const Args& a) {
  using memsnav::InputError;
  namespace ex = memsnav::experiment;
  std::vector<std::string> names;
  if (a.name == "all") {
    names = ex::experiment_names();
  } else {
    bool ok = false;
    for (const auto& n : ex::experiment_names()) ok = ok || n == a.name;
    if (!ok) throw InputError("<command line>", 0, "NAME", "unknown experiment '" + a.name + "' (stationary, rotary, "
                              "track-1d, planar-2d, bias-analysis, spec-tests, all)");
    names.push_back(a.name);
  }
  if (a.runs == 0) throw InputError("<command line>", 0, "--runs", "must be >= 1");
  if (a.format != "png" && a.format != "svg") throw InputError("<command line>", 0, "--format", "must be png or svg");
  ex::Options opt;
  opt.runs = a.runs;
  opt.seed = a.seed;
  if (!a.method.empty()) {
    opt.method = ex::parse_method(a.method);
    if (!opt.method) {
      std::string names;
      for (const auto& n : ex::method_names()) names += (names.empty() ? "" : ", ") + n;
      throw InputError("<command line>", 0, "--method", "unknown method '" + a.method + "' (methods: " + names + ")");
    }
  }
  if (a.errors == "report") opt.switches = memsnav::sim::ErrorSwitches::report_2007();
  else if (a.errors == "all") opt.switches = memsnav::sim::ErrorSwitches::all_on();
  else if (a.errors == "none") opt.switches = memsnav::sim::ErrorSwitches::none();
  else throw InputError("<command line>", 0, "--errors", "must be report, all or none");
  for (const auto& sw : a.switches) {
    const auto eq = sw.find('=');
    const std::string key = sw.substr(0, eq), val = eq == std::string::npos ? "" : sw.substr(eq + 1);
    if (eq == std::string::npos || (val != "on" && val != "off") || !opt.switches.set(key, val == "on"))
      throw InputError("<command line>", 0, "--switch", "expected NAME=on|off with NAME one of the simulator's error "
                       "switches (white_noise, output_filter, ..., noise_spikes), got '" + sw + "'");
  }
  if (a.spike_probability >= 0.0) {
    if (!(a.spike_probability <= 1.0)) throw InputError("<command line>", 0, "--spike-probability", "must be in [0, 1]");
    opt.params.spike_probability = a.spike_probability;
  }
  opt.testbed = memsnav::io::load_testbed(a.profile);
  opt.testbed_initial = memsnav::io::load_testbed(a.initial_profile);
  opt.trace_runs = a.plots.empty() ? 0 : a.traces;
  opt.envelopes = !a.plots.empty();
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto tables = memsnav::io::load_report_tables(a.report_dir.empty() ? memsnav::io::report_data_dir()
                                                                           : std::filesystem::path(a.report_dir));
  std::vector<ex::Result> results;
  for (const auto& n : names) {
    const auto t0 = std::chrono::steady_clock::now();
    opt.progress = [&](std::size_t done, std::size_t total) {
      if (tty) std::cerr << fmt::format("\rexperiment {}: {}/{} runs", n, done, total) << std::flush;
    };
    results.push_back(ex::run_experiment(n, opt));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << (tty ? "\r" : "") << fmt::format("experiment {}: {} runs in {:.2f} s\n", n, a.runs, s);
    if (!a.plots.empty()) {
      for (const auto& p : memsnav::io::write_experiment_figures(a.plots, results.back(), "." + a.format))
        std::cerr << "wrote " << p.string() << "\n";
    }
  }
  if (a.json) {
    const auto j = a.name == "all" ? memsnav::io::all_json(results, a.runs, a.seed, tables)
                                   : memsnav::io::experiment_json(results.front(), tables);
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& r : results) memsnav::io::print_experiment(std::cout, r, tables);
  }
}

const memsnav::cli::Registrar reg{"experiment", [](CLI::App& root) {
  auto a = std::make_shared<Args>();
  auto* c = root.add_subcommand("experiment",
                                "The report's test plan (section 6) as a seeded Monte Carlo over simulated units, "
                                "beside the report's published tables");
  c->add_option("NAME", a->name, "stationary | rotary | track-1d | planar-2d | bias-analysis | spec-tests | all")
      ->required();
  c->add_option("--runs", a->runs, "Simulated units (runs) per case (default 100)");
  c->add_option("--seed", a->seed, "Seed; run r uses derive_seed(seed, r) (default 1)");
  std::string names;
  for (const auto& n : ex_names()) names += (names.empty() ? "" : ", ") + n;
  c->add_option("--method", a->method,
                "Processing: legacy (default; threshold as the report ran each test), legacy-threshold,\n"
                "legacy-nothreshold, whole-bias, recal-50, or any navigator (modern = planar); all: " + names +
                    " (see docs/experiments.md)");
  c->add_option("--profile", a->profile, "Test-bed profile of the final configuration (default testbed-2007)");
  c->add_option("--initial-profile", a->initial_profile,
                "Test-bed profile of the initial test without the 1 Hz capacitors (default testbed-2007-initial)");
  c->add_flag("--json", a->json, "Print one JSON object {experiment, runs, seed, summary, report} instead of tables");
  c->add_option("--plots", a->plots, "Write figures (trajectories, sensors, error growth, histograms) into DIR");
  c->add_option("--format", a->format, "Figure format: png or svg (default png)");
  c->add_option("--traces", a->traces, "Runs per case drawn in the trajectory figure (default 5)");
  c->add_option("--errors", a->errors,
                "Simulator error set: report (default: the effects the report's test bed showed), all, none");
  c->add_option("--switch", a->switches, "Override one error switch, NAME=on|off (repeatable), e.g. noise_spikes=off");
  c->add_option("--spike-probability", a->spike_probability,
                "Noise-spike probability per sample and channel (simulator default 0.008)");
  c->add_option("--report-dir", a->report_dir, "Folder of the report's tables (default <source>/data/report-2007)");
  c->callback([a] { run(*a); });
}};

}  // namespace
