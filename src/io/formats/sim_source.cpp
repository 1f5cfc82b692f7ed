#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/parse.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/scenario_yaml.hpp"

namespace memsnav::io {

std::shared_ptr<const sim::Trajectory> sim_scenario(const std::string& name_or_yaml, double preroll_s,
                                                    double duration_s, const std::string& where) {
  const auto ends_with = [&](const std::string& suf) {
    return name_or_yaml.size() >= suf.size() &&
           name_or_yaml.compare(name_or_yaml.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (ends_with(".yaml") || ends_with(".yml") || name_or_yaml.find('/') != std::string::npos) {
    ScenarioSpec spec = load_scenario(name_or_yaml);
    if (preroll_s >= 0.0) spec.common.preroll_s = preroll_s;
    return spec.make();
  }
  try {
    return sim::make_named(name_or_yaml, preroll_s, duration_s);
  } catch (const std::invalid_argument& e) {
    std::string names;
    for (const auto& n : sim::scenario_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(where, 0, "scenario", std::string(e.what()) + " (built-in: " + names + "; or a scenario .yaml file)");
  }
}

sim::ErrorSwitches sim_error_preset(const std::string& name, const std::string& where) {
  if (name == "all") return sim::ErrorSwitches::all_on();
  if (name == "none") return sim::ErrorSwitches::none();
  if (name == "report") return sim::ErrorSwitches::report_2007();
  throw InputError(where, 0, "errors", "unknown preset '" + name + "' (all, none, report, list)");
}

void apply_sim_error_switches(sim::ErrorSwitches& sw, const std::string& list, bool on, const std::string& where) {
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = list.find_first_of(",+", start);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(start, end - start);
    if (!name.empty() && !sw.set(name, on)) {
      std::string names;
      for (const auto& n : sim::ErrorSwitches::names()) names += (names.empty() ? "" : ", ") + n;
      throw InputError(where, 0, on ? "enable" : "disable", "unknown error source '" + name + "' (known: " + names + ")");
    }
    start = end + 1;
  }
}

SimSpec parse_sim_spec(const std::string& rest) {
  const std::string spec = "sim:" + rest;
  SimSpec s;
  s.scenario = rest;
  std::string params;
  if (const auto comma = rest.find(','); comma != std::string::npos) {
    s.scenario = rest.substr(0, comma);
    params = rest.substr(comma + 1);
  }
  if (s.scenario.empty()) throw InputError(spec, 0, "scenario", "missing scenario (e.g. sim:stationary)");
  const auto seconds = [&](const std::string& v, const std::string& k) {
    const double x = parse_double(v, spec, 0, k);
    if (!(x >= 0.0 && x <= 1e7)) throw InputError(spec, 0, k, "must be 0..1e7 s");
    return x;
  };
  std::size_t start = 0;
  while (start < params.size()) {
    std::size_t end = params.find(',', start);
    if (end == std::string::npos) end = params.size();
    const std::string kv = params.substr(start, end - start);
    start = end + 1;
    if (kv.empty()) continue;
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw InputError(spec, 0, kv, "expected key=value");
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "errors") s.errors = v;
    else if (k == "enable") s.enable = v;
    else if (k == "disable") s.disable = v;
    else if (k == "testbed") s.testbed = v;
    else if (k == "preroll_s") s.preroll_s = seconds(v, k);
    else if (k == "duration_s") s.duration_s = seconds(v, k);
    else if (k == "unit") {
      const long long u = parse_integer(v, spec, 0, k);
      if (u < 0) throw InputError(spec, 0, k, "must be >= 0");
      s.unit = static_cast<std::uint64_t>(u);
    } else {
      throw InputError(spec, 0, k, "unknown key (allowed: errors, enable, disable, testbed, preroll_s, duration_s, unit)");
    }
  }
  // The names are checked here (pure); the scenario and the test bed when the source is opened.
  sim::ErrorSwitches sw = sim_error_preset(s.errors, spec);
  apply_sim_error_switches(sw, s.enable, true, spec);
  apply_sim_error_switches(sw, s.disable, false, spec);
  return s;
}

std::unique_ptr<Source> open_sim_source(const SimSpec& ss, const std::string& spec, const SourceOptions& opt) {
  const std::string& scenario = ss.scenario;
  const std::string& errors = ss.errors;
  const std::string& enable = ss.enable;
  const std::string& disable = ss.disable;
  const std::string testbed = ss.testbed.value_or(opt.testbed);
  const double preroll_s = ss.preroll_s.value_or(-1.0), duration_s = ss.duration_s.value_or(-1.0);
  const std::uint64_t unit = ss.unit;
  sim::SimConfig sc;
  sc.switches = sim_error_preset(errors, spec);
  apply_sim_error_switches(sc.switches, enable, true, spec);
  apply_sim_error_switches(sc.switches, disable, false, spec);
  sc.seed = opt.seed;
  sc.unit_index = unit;
  const double stationary_len = duration_s >= 0.0 ? duration_s : 120.0;
  auto traj = sim_scenario(scenario, preroll_s, stationary_len, spec);
  if (duration_s >= 0.0) sc.duration_s = duration_s;
  if (opt.frames_hint > 0 && duration_s < 0.0) {
    // The caller knows how many frames it needs: deliver exactly those, resting after the scenario.
    sc.max_frames = static_cast<std::int64_t>(opt.frames_hint);
    const double need_s = static_cast<double>(opt.frames_hint) * sc.timing.gap_interval_s;
    sc.duration_s = std::max(traj->duration_s(), need_s);
  }
  if (opt.rate_hz > 0.0) sc.timing.mean_interval_s = 1.0 / opt.rate_hz;
  const sensor::TestBedConfig cfg = load_testbed(testbed);
  RecordingInfo info;
  info.profile = cfg.name;
  info.device = "sim:" + scenario + " seed=" + std::to_string(opt.seed);
  info.time_source = "simulator clock";
  try {
    return std::make_unique<SimSource>(std::make_unique<sim::TestBedSimulator>(cfg, std::move(traj), sc, info));
  } catch (const std::invalid_argument& e) {
    throw InputError(spec, 0, "", e.what());
  }
}

}  // namespace memsnav::io
