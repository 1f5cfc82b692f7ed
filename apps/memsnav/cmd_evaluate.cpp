// `memsnav evaluate FILE... --method M`: app::evaluate (navigate over many recordings, the metrics of
// nav/evaluation.hpp per file and their mean / median / 95th percentile); prints the table or --json.
#include <fmt/core.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "memsnav/app/evaluate.hpp"
#include "nav_cli.hpp"
#include "request_errors.hpp"

namespace evaluate_command {
namespace {

namespace app = memsnav::app;
namespace nav_cli = memsnav::cli::nav_cli;

struct EvaluateArgs {
  std::vector<std::string> files;
  std::vector<std::string> references;
  nav_cli::NavOptions nav;
  bool json = false;
};

nlohmann::ordered_json opt(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json result_json(const app::EvaluateResult& r) {
  nlohmann::ordered_json j;
  j["method"] = r.method;
  j["files"] = nlohmann::ordered_json::array();
  for (const auto& row : r.rows) {
    nlohmann::ordered_json f;
    f["source"] = row.source;
    f["reference"] = row.reference.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(row.reference);
    f["samples"] = row.samples;
    f["duration_s"] = row.duration_s;
    f["distance_travelled_m"] = row.distance_travelled_m;
    f["return_to_start_m"] = row.return_to_start_m;
    f["return_to_start_percent"] = opt(row.return_to_start_percent);
    f["armse_2d_m"] = opt(row.armse_2d_m);
    f["final_error_xy_m"] = opt(row.final_error_xy_m);
    f["heading_drift_deg_per_min"] = opt(row.heading_drift_deg_per_min);
    f["stance_fraction"] = opt(row.stance_fraction);
    if (row.detector_threshold) f["detector_threshold"] = *row.detector_threshold;
    f["steps"] = row.steps ? nlohmann::ordered_json(*row.steps) : nlohmann::ordered_json(nullptr);
    f["published_armse_m"] = opt(row.published_armse_m);
    j["files"].push_back(f);
  }
  nlohmann::ordered_json s = nlohmann::ordered_json::object();
  for (const auto& c : r.summary) {
    if (c.stats.n == 0) continue;
    s[c.name] = {{"n", c.stats.n},     {"mean", c.stats.mean}, {"median", c.stats.median},
                 {"p95", c.stats.p95}, {"min", c.stats.min},   {"max", c.stats.max}};
  }
  j["summary"] = s;
  return j;
}

std::string cell(const std::optional<double>& v, int precision) {
  return v ? fmt::format("{:.{}f}", *v, precision) : std::string("-");
}

// The table: one row per file, then mean / median / p95 of each column. Units in the header.
void print_table(const app::EvaluateResult& r) {
  fmt::print("evaluate: method {}, {} file(s)\n\n", r.method, r.rows.size());
  fmt::print("{:<34} {:>8} {:>9} {:>10} {:>9} {:>7} {:>9} {:>9} {:>10} {:>7} {:>6} {:>9}\n", "file", "samples",
             "time (s)", "path (m)", "rts (m)", "rts %", "ARMSE (m)", "end (m)", "hdg deg/min", "stance", "steps",
             "publ. (m)");
  for (const auto& row : r.rows) {
    std::string name = std::filesystem::path(row.source).filename().string();
    if (name.size() > 34) name = name.substr(0, 31) + "...";
    fmt::print("{:<34} {:>8} {:>9.2f} {:>10.3f} {:>9.4f} {:>7} {:>9} {:>9} {:>10} {:>7} {:>6} {:>9}\n", name,
               row.samples, row.duration_s, row.distance_travelled_m, row.return_to_start_m,
               cell(row.return_to_start_percent, 2), cell(row.armse_2d_m, 4), cell(row.final_error_xy_m, 4),
               cell(row.heading_drift_deg_per_min, 3),
               row.stance_fraction ? fmt::format("{:.1f}%", 100.0 * *row.stance_fraction) : std::string("-"),
               row.steps ? std::to_string(*row.steps) : std::string("-"), cell(row.published_armse_m, 4));
  }
  fmt::print("\n{:<38} {:>4} {:>12} {:>12} {:>12}\n", "column (unit)", "n", "mean", "median", "p95");
  static const std::vector<std::pair<std::string, std::string>> units{{"duration_s", "s"},
                                                                      {"distance_travelled_m", "m"},
                                                                      {"return_to_start_m", "m"},
                                                                      {"return_to_start_percent", "%"},
                                                                      {"armse_2d_m", "m"},
                                                                      {"final_error_xy_m", "m"},
                                                                      {"heading_drift_deg_per_min", "deg/min"},
                                                                      {"stance_fraction", "0..1"},
                                                                      {"steps", "count"},
                                                                      {"published_armse_m", "m"}};
  for (const auto& c : r.summary) {
    if (c.stats.n == 0) continue;
    std::string unit;
    for (const auto& [k, u] : units)
      if (k == c.name) unit = u;
    fmt::print("{:<38} {:>4} {:>12.5g} {:>12.5g} {:>12.5g}\n", c.name + " (" + unit + ")", c.stats.n, c.stats.mean,
               c.stats.median, c.stats.p95);
  }
  fmt::print(
      "\nrts = return-to-start error (and % of the path); ARMSE = PyShoe-aligned 2-D ARMSE against the "
      "reference; end = horizontal error at the last reference point; hdg = heading drift (course drift "
      "against the reference, else while still); publ. = the data publisher's own ARMSE\n");
}

void run(const EvaluateArgs& a) {
  app::EvaluateRequest q;
  q.sources = a.files;
  q.references = a.references;
  q.navigate = nav_cli::make_request(a.nav, "");
  if (!a.nav.quiet)
    q.progress = [](const std::string& what, std::uint64_t done, std::uint64_t total) {
      if (done < total) std::cerr << fmt::format("{} ({} of {})\n", what, done + 1, total);
    };
  q.navigate.progress = {};
  const app::EvaluateResult r = memsnav::cli::run_request(nav_cli::option_names(), [&] { return app::evaluate(q); });
  for (const auto& n : r.notes) std::cerr << "evaluate: note: " << n << "\n";
  if (a.json) {
    std::cout << result_json(r).dump() << "\n";
    return;
  }
  print_table(r);
}

const memsnav::cli::Registrar reg{
    "evaluate", [](CLI::App& root) {
      auto args = std::make_shared<EvaluateArgs>();
      auto* cmd = root.add_subcommand(
          "evaluate",
          "Navigate many recordings with one method and one configuration and measure each: return-to-start error,\n"
          "2-D ARMSE against a reference (PyShoe alignment), heading drift; mean, median and 95th percentile over the\n"
          "files. A PyShoe .mat carries its own reference. See docs/navigation.md.");
      cmd->add_option("FILE", args->files, "Recordings (source specs, as for navigate)")
          ->required()
          ->check(CLI::Validator(nav_cli::check_source_arg, "FILE"));
      cmd->add_option(
          "--reference", args->references,
          "Reference track per FILE, in the same order (.mat, RTKLIB .pos, trajectory CSV t_s,x_m,y_m,z_m); "
          "default: each file's own (PyShoe gt)");
      nav_cli::add_nav_options(*cmd, args->nav);
      cmd->add_flag("--json", args->json,
                    "Print one JSON object {\"method\", \"files\": [...], \"summary\": {column: {n, mean, median, p95, "
                    "min, max}}}");
      cmd->callback([args] { run(*args); });
    }};

}  // namespace
}  // namespace evaluate_command
