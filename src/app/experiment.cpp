#include "memsnav/app/experiment.hpp"

#include <algorithm>

#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::app {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& n : v) s += (s.empty() ? "" : ", ") + n;
  return s;
}

experiment::Options options_of(const ExperimentRequest& q) {
  namespace ex = experiment;
  if (q.runs == 0) throw RequestError("runs", "must be >= 1");
  if (q.format != "png" && q.format != "svg") throw RequestError("format", "must be png or svg");
  ex::Options opt;
  opt.runs = q.runs;
  opt.seed = q.seed;
  if (!q.method.empty()) {
    opt.method = ex::parse_method(q.method);
    if (!opt.method)
      throw RequestError("method", "unknown method '" + q.method + "' (methods: " + joined(ex::method_names()) + ")");
    // The filters and step-and-heading are shown beside the report's legacy method on the same
    // simulated recordings (the planar strapdown keeps its own output, compared separately).
    if (opt.method->variant == ex::Variant::navigator && opt.method->navigator != "legacy" &&
        opt.method->navigator != "planar")
      opt.beside = ex::method(ex::Variant::legacy);
  }
  opt.still_events = q.still_events;
  if (q.errors == "report") opt.switches = sim::ErrorSwitches::report_2007();
  else if (q.errors == "all") opt.switches = sim::ErrorSwitches::all_on();
  else if (q.errors == "none") opt.switches = sim::ErrorSwitches::none();
  else throw RequestError("errors", "must be report, all or none");
  for (std::size_t i = 0; i < q.switches.size(); ++i) {
    const std::string& sw = q.switches[i];
    const auto eq = sw.find('=');
    const std::string key = sw.substr(0, eq), val = eq == std::string::npos ? "" : sw.substr(eq + 1);
    if (eq == std::string::npos || (val != "on" && val != "off") || !opt.switches.set(key, val == "on"))
      throw RequestError("switches[" + std::to_string(i) + "]",
                         "expected NAME=on|off with NAME one of the simulator's error switches (white_noise, "
                         "output_filter, ..., noise_spikes), got '" + sw + "'");
  }
  if (q.spike_probability) {
    if (!(*q.spike_probability >= 0.0 && *q.spike_probability <= 1.0))
      throw RequestError("spike_probability", "must be in [0, 1]");
    opt.params.spike_probability = *q.spike_probability;
  }
  opt.testbed = io::load_testbed(q.profile);
  opt.testbed_initial = io::load_testbed(q.initial_profile);
  opt.trace_runs = q.plots ? q.traces : 0;
  opt.envelopes = q.plots.has_value();
  return opt;
}

}  // namespace

ExperimentResult run_experiments(const ExperimentRequest& q) {
  namespace ex = experiment;
  std::vector<std::string> names;
  const auto& all = ex::experiment_names();
  if (q.name == "all") names = all;
  else if (std::find(all.begin(), all.end(), q.name) != all.end()) names.push_back(q.name);
  else throw RequestError("name", "unknown experiment '" + q.name + "' (" + joined(all) + ", all)");
  ex::Options opt = options_of(q);
  ExperimentResult res;
  res.tables = io::load_report_tables(q.report_dir ? *q.report_dir : io::report_data_dir());
  for (const auto& n : names) {
    opt.progress = [&](std::size_t done, std::size_t total) {
      if (q.progress) q.progress("experiment " + n, done, total);
    };
    res.results.push_back(ex::run_experiment(n, opt));
    if (q.plots)
      for (auto& p : io::write_experiment_figures(*q.plots, res.results.back(), "." + q.format)) res.figures.push_back(p);
  }
  return res;
}

}  // namespace memsnav::app
