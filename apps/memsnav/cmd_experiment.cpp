// `memsnav experiment NAME`: the report's test plan (section 6) as seeded Monte Carlo experiments over
// simulated units, printed beside the report's published tables (data/report-2007), optionally as JSON
// and figures. The job is app::run_experiments; this file parses, calls and prints. See docs/experiments.md.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "command.hpp"
#include "memsnav/app/experiment.hpp"
#include "memsnav/io/experiment_report.hpp"
#include "request_errors.hpp"

namespace experiment_command {
namespace {

struct Args {
  std::string name;
  std::size_t runs = 100;
  std::uint64_t seed = 1;
  std::string method;
  bool still_events = false;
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
  namespace app = memsnav::app;
  app::ExperimentRequest q;
  q.name = a.name;
  q.runs = a.runs;
  q.seed = a.seed;
  q.method = a.method;
  q.still_events = a.still_events;
  q.profile = a.profile;
  q.initial_profile = a.initial_profile;
  q.errors = a.errors;
  q.switches = a.switches;
  if (a.spike_probability >= 0.0) q.spike_probability = a.spike_probability;
  if (!a.plots.empty()) q.plots = a.plots;
  q.format = a.format;
  q.traces = a.traces;
  if (!a.report_dir.empty()) q.report_dir = a.report_dir;
  const bool tty = isatty(fileno(stderr)) != 0;
  auto t0 = std::chrono::steady_clock::now();
  q.progress = [&](const std::string& what, std::uint64_t done, std::uint64_t total) {
    if (tty) std::cerr << fmt::format("\r{}: {}/{} runs", what, done, total) << std::flush;
    if (done == total) {
      const auto now = std::chrono::steady_clock::now();
      std::cerr << (tty ? "\r" : "")
                << fmt::format("{}: {} runs in {:.2f} s\n", what, a.runs, std::chrono::duration<double>(now - t0).count());
      t0 = now;
    }
  };
  const app::ExperimentResult r = memsnav::cli::run_request(
      {{"name", "NAME"}, {"runs", "--runs"}, {"method", "--method"}, {"errors", "--errors"},
       {"spike_probability", "--spike-probability"}, {"format", "--format"}, {"switches", "--switch"}},
      [&] { return app::run_experiments(q); });
  for (const auto& p : r.figures) std::cerr << "wrote " << p.string() << "\n";
  if (a.json) {
    const auto j = a.name == "all" ? memsnav::io::all_json(r.results, a.runs, a.seed, r.tables)
                                   : memsnav::io::experiment_json(r.results.front(), r.tables);
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& res : r.results) memsnav::io::print_experiment(std::cout, res, r.tables);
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
  c->add_flag("--still-events", a->still_events,
              "Navigator methods: signal the simulated stops as still events (an operator's button) instead of\n"
              "leaving them to the navigator's own detection");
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
  c->add_option("--report-dir", a->report_dir, "Folder of the report's tables (default <data dir>/data/report-2007)");
  c->callback([a] { run(*a); });
}};

}  // namespace
}  // namespace experiment_command
