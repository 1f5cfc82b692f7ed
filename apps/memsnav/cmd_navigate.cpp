// `memsnav navigate FILE --method M`: one recording through one navigator (app::navigate); prints the
// summary (or one JSON object), writes the trajectory CSV and the figure. Options shared with evaluate
// are in nav_cli.hpp; the configuration format is io/nav_config.hpp (docs/navigation.md).
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "command.hpp"
#include "memsnav/app/navigate.hpp"
#include "memsnav/io/nav_config.hpp"
#include "memsnav/io/reference.hpp"
#include "memsnav/io/rtklib_pos.hpp"
#include "nav_cli.hpp"
#include "request_errors.hpp"

namespace navigate_command {
namespace {

namespace app = memsnav::app;
namespace nav_cli = memsnav::cli::nav_cli;

struct NavigateArgs {
  std::string file;
  nav_cli::NavOptions nav;
  bool json = false;
  bool print_config = false;
  std::string trajectory;
  std::string plot;
  std::string fixes;
  std::optional<double> outage_s;
  std::string reference;
};

nlohmann::ordered_json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json result_json(const app::NavigateResult& r) {
  nlohmann::ordered_json j;
  j["method"] = r.method;
  j["samples"] = r.samples;
  j["duration_s"] = r.duration_s;
  j["final_position_m"] = {r.final_position_m.x(), r.final_position_m.y(), r.final_position_m.z()};
  j["distance_travelled_m"] = r.distance_travelled_m;
  j["stance_fraction"] = optional_json(r.stance_fraction);
  j["steps"] = r.steps ? nlohmann::ordered_json(*r.steps) : nlohmann::ordered_json(nullptr);
  j["final_heading_deg"] = r.final_heading_deg;
  j["return_to_start_m"] = r.return_to_start_m;
  j["rate_hz"] = r.rate_hz;
  j["clipped_samples"] = r.clipped_samples;
  j["still_heading_drift_deg_per_min"] = optional_json(r.still_heading_drift_deg_per_min);
  if (r.reference) {
    j["reference"] = {{"name", r.reference->name},
                      {"points", r.reference->points},
                      {"armse_2d_m", r.reference->armse.armse_m},
                      {"final_error_xy_m", r.reference->armse.final_error_xy_m},
                      {"course_drift_deg_per_min", optional_json(r.reference->course_drift_deg_per_min)}};
  }
  if (r.detector_choice) {
    nlohmann::ordered_json c = nlohmann::ordered_json::array();
    for (const auto& k : r.detector_choice->candidates)
      c.push_back({{"threshold", k.threshold},
                   {"zupts", k.zupts},
                   {"residual_mps", std::isfinite(k.residual_mps) ? nlohmann::ordered_json(k.residual_mps)
                                                                  : nlohmann::ordered_json(nullptr)}});
    j["detector_auto"] = {{"threshold", r.detector_choice->threshold}, {"candidates", c}};
  }
  if (r.smoothed_samples > 0) j["smoother"] = {{"method", "rts"}, {"samples", r.smoothed_samples}};
  if (r.retime)
    j["retimed"] = {{"rate_hz", r.retime->rate_hz},
                    {"rate_given", r.retime->rate_given},
                    {"rate_of_source", r.retime->rate_of_source},
                    {"logger_duplicates", r.retime->logger_duplicates},
                    {"max_offset_s", r.retime->max_offset_s},
                    {"segments", r.retime->segments}};
  else
    j["retimed"] = nullptr;
  j["source"] = r.source;
  return j;
}

void print_text(const app::NavigateResult& r) {
  const auto& p = r.final_position_m;
  fmt::print("navigate: {} with method {}: {} samples over {:.3f} s ({:.5g} Hz)\n", r.source, r.method, r.samples,
             r.duration_s, r.rate_hz);
  fmt::print("Final position: x = {:.4f} m, y = {:.4f} m, z = {:.4f} m (x initial forward, y initial right, z down)\n",
             p.x(), p.y(), p.z());
  fmt::print("Final heading: {:.2f} deg (clockwise from the initial forward direction)\n", r.final_heading_deg);
  const double pct = r.distance_travelled_m > 0.0 ? 100.0 * r.return_to_start_m / r.distance_travelled_m : 0.0;
  fmt::print("Distance travelled: {:.3f} m; end to start: {:.4f} m ({:.3g} % of the distance)\n",
             r.distance_travelled_m, r.return_to_start_m, pct);
  if (r.stance_fraction)
    fmt::print("Stance: {:.1f} % of the samples; steps: {}\n", 100.0 * *r.stance_fraction,
               r.steps ? std::to_string(*r.steps) : std::string("n/a"));
  else
    fmt::print("Stance: the method flags no still periods; steps: {}\n",
               r.steps ? std::to_string(*r.steps) : std::string("n/a"));
  if (r.detector_choice) {
    const auto& c = *r.detector_choice;
    const auto best = std::find_if(c.candidates.begin(), c.candidates.end(),
                                   [&c](const auto& k) { return k.threshold == c.threshold; });
    fmt::print("Detector auto: SHOE threshold {:.4g} chosen of {} candidates {:.4g} .. {:.4g} (its {} updates met "
               "{:.4g} m/s, cubic mean)\n",
               c.threshold, c.candidates.size(), c.candidates.front().threshold, c.candidates.back().threshold,
               best != c.candidates.end() ? best->zupts : 0,
               best != c.candidates.end() ? best->residual_mps : std::nan(""));
  }
  if (r.smoothed_samples > 0)
    fmt::print("Smoother rts: {} samples smoothed (track, path length and reference metrics are the smoothed "
               "track's; the final position is the filter's)\n",
               r.smoothed_samples);
  if (r.still_heading_drift_deg_per_min)
    fmt::print("Heading drift while still: {:.4g} deg/min\n", *r.still_heading_drift_deg_per_min);
  if (r.reference) {
    const auto& m = *r.reference;
    fmt::print(
        "Reference {}: 2-D ARMSE {:.4f} m over {} points (PyShoe alignment{}), final horizontal error "
        "{:.4f} m, course drift {}\n",
        m.name, m.armse.armse_m, m.points,
        m.armse.aligned ? fmt::format(", rotated {:.2f} deg", m.armse.rotation_rad * 180.0 / 3.141592653589793)
                        : ", never 0.8 m from the start: not rotated",
        m.armse.final_error_xy_m, nav_cli::with_unit(m.course_drift_deg_per_min, "deg/min"));
  }
  if (r.fixes_used + r.fixes_withheld > 0)
    fmt::print("Position fixes: {} used, {} withheld in outages\n", r.fixes_used, r.fixes_withheld);
  if (r.outage_report) {
    // Times from the first sample (what a reader compares with the plot); the record's own clock beside.
    const double t0 = static_cast<double>(r.first_t_ns) * 1e-9;
    for (const auto& o : r.outage_report->outages)
      fmt::print("Outage {:.1f} .. {:.1f} s after the first sample (record clock {:.1f} s): horizontal error at its end "
                 "{:.3f} m (fix sigma {:.3f} m)\n",
                 o.outage.start_s - t0, o.outage.end_s - t0, o.outage.start_s, o.horizontal_error_m, o.ref_sigma_h_m);
  }
  for (const auto& f : r.files) fmt::print("Wrote {}\n", f.string());
}

void run(const NavigateArgs& a) {
  namespace io = memsnav::io;
  if (a.print_config) {
    app::NavigateRequest q = nav_cli::make_request(a.nav, a.file);
    std::cout << io::format_nav_config(app::effective_config(q));
    return;
  }
  if (a.file.empty()) throw CLI::ValidationError("FILE", "a recording is required (or --print-config)");
  app::NavigateRequest q = nav_cli::make_request(a.nav, a.file);
  if (!a.trajectory.empty()) q.trajectory_out = a.trajectory;
  if (!a.fixes.empty()) {
    for (const auto& f : io::position_fixes(io::read_rtklib_pos(a.fixes))) q.fixes.push_back(f.fix);
    if (a.outage_s && !q.fixes.empty())
      q.outages = memsnav::nav::gnss::publisher_schedule(static_cast<double>(q.fixes.front().t_ns) * 1e-9,
                                                         static_cast<double>(q.fixes.back().t_ns) * 1e-9, *a.outage_s);
  } else if (a.outage_s) {
    throw CLI::ValidationError("--outage-s", "needs --fixes (the outages remove position fixes)");
  }
  if (!a.reference.empty()) q.reference = io::read_reference_track(a.reference);
  if (!a.plot.empty()) q.plot_out = a.plot;
  q.keep_track = !a.plot.empty();
  const app::NavigateResult r = memsnav::cli::run_request(nav_cli::option_names(), [&] { return app::navigate(q); });
  if (q.progress && r.samples >= (1U << 16)) std::cerr << "\n";
  for (const auto& n : r.notes) std::cerr << "navigate: note: " << n << "\n";
  if (a.json) {
    std::cout << result_json(r).dump() << "\n";
    return;
  }
  print_text(r);
}

const memsnav::cli::Registrar reg{
    "navigate", [](CLI::App& root) {
      auto args = std::make_shared<NavigateArgs>();
      auto* cmd = root.add_subcommand(
          "navigate",
          "Navigate one recording with one method (zero-velocity-aided INS, step-and-heading, the report's\n"
          "pipeline, ...): final position, distance, stance, steps; trajectory CSV and figure. See "
          "docs/navigation.md.");
      cmd->add_option("FILE", args->file,
                      "Recording (source spec: FILE, csv:FILE, legacy:DIR, mpu6050:FILE, sim:SCENARIO, and the\n"
                      "navigation formats of docs/nav_data.md)")
          ->check(CLI::Validator(nav_cli::check_source_arg, "FILE"));
      nav_cli::add_nav_options(*cmd, args->nav);
      cmd->add_flag("--json", args->json,
                    "Print one JSON object {\"method\", \"samples\", \"duration_s\", \"final_position_m\": [x, y, z], "
                    "\"distance_travelled_m\", \"stance_fraction\", \"steps\", ...} instead of text");
      cmd->add_option("--trajectory", args->trajectory,
                      "Write the track as CSV t_s,x_m,y_m,z_m,yaw_deg (n frame: x initial forward, y initial right, "
                      "z down; origin at the start; yaw clockwise)");
      cmd->add_option("--plot", args->plot,
                      "Write the figure (.png or .svg, gnuplot): path from above with stance points, height, detector "
                      "output and heading against time");
      cmd->add_option(
          "--fixes", args->fixes,
          "RTKLIB .pos position fixes (fix and float epochs, local NED about the first) given to the navigator "
          "(methods that use fixes: ins)");
      cmd->add_option(
             "--outage-s", args->outage_s,
             "Remove the fixes for this long at a time, as the rtk-imu-walk publisher does (GNSS for 25 s, then "
             "outages of S s every 3 S s, none in the last 45 s); prints the horizontal error at each outage's end")
          ->check(CLI::PositiveNumber);
      cmd->add_option("--reference", args->reference,
                      "Reference track (.mat gt, RTKLIB .pos, trajectory CSV): 2-D ARMSE and the figure's reference");
      cmd->add_flag("--print-config", args->print_config,
                    "Print the configuration in force (defaults with the --config files applied) as YAML and exit");
      cmd->callback([args] { run(*args); });
    }};

}  // namespace
}  // namespace navigate_command
