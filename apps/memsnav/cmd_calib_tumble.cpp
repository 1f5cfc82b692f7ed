// `memsnav calib tumble`: +-1 g tumble and six-position fit (app::calib_tumble) from readings, from
// one recording per pose (--plus-file/--minus-file, the report's 5.2.1 on two recordings), or from
// recordings whose static intervals are detected and assigned to poses.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_tumble.hpp"
#include "memsnav/core/units.hpp"

namespace fs = std::filesystem;

namespace memsnav::cli::calib {
namespace calib_tumble_command {
namespace {

using nlohmann::json;
const char* kAxis[3] = {"x", "y", "z"};

json jnum(double v) { return std::isfinite(v) ? json(v) : json(); }

void readings_out(const app::TumbleReadingsResult& r, bool as_json, json& j) {
  for (std::size_t i = 0; i < r.axis.size(); ++i) {
    const auto& x = r.axis[i];
    j["axes"].push_back({{"axis", kAxis[i]}, {"scale_per_g", x.scale_per_g}, {"bias", x.bias},
                         {"zero_g_minus_midpoint", jnum(x.zero_g_mismatch)}, {"unit", r.unit}});
    if (!as_json)
      std::cout << fmt::format("axis {}: SF = (V+g - V-g)/2 = {:.4f} {}/g, bias = (V+g + V-g)/2 = {:.4f} {}{}\n", kAxis[i],
                               x.scale_per_g, r.unit, x.bias, r.unit,
                               std::isfinite(x.zero_g_mismatch) ? fmt::format(", 0 g reading - bias = {:+.4f} {}", x.zero_g_mismatch, r.unit)
                                                                : "");
  }
}

void files_out(const app::TumbleFilesResult& r, bool as_json) {
  const bool corrected = !std::isnan(r.supply_measured_V);
  const auto& x = r.axis;
  const std::string text = fmt::format(
      "V+g = {:.6f} V, V-g = {:.6f} V\nSF = {:.6f} V/g ({:.2f} mV/g, datasheet {:.0f}..{:.0f}: {})\n"
      "B  = {:.6f} V (datasheet {:.3g}..{:.3g} V: {}){}\n",
      r.v_plus_g_V, r.v_minus_g_V, x.scale_per_g, x.scale_per_g * 1e3, r.sf_min_V_per_g * 1e3, r.sf_max_V_per_g * 1e3,
      r.sf_within_datasheet ? "within" : "OUTSIDE", x.bias, r.bias_min_V, r.bias_max_V, r.bias_within_datasheet ? "within" : "OUTSIDE",
      corrected ? fmt::format("\n(referred from the measured supply {:.4f} V to {:.4g} V)", r.supply_measured_V, r.supply_reference_V) : "");
  print_json_or(as_json,
                json{{"channel", r.channel}, {"v_plus_g_V", r.v_plus_g_V}, {"v_minus_g_V", r.v_minus_g_V},
                     {"sf_V_per_g", x.scale_per_g}, {"sf_V_per_mps2", x.scale_per_g / units::kStandardGravity}, {"bias_V", x.bias},
                     {"sf_within_datasheet", r.sf_within_datasheet}, {"bias_within_datasheet", r.bias_within_datasheet},
                     {"supply_measured_V", corrected ? json(r.supply_measured_V) : json(nullptr)}},
                text, r.calibration_id);
}

void recordings_json(const app::TumbleRecordingsResult& rr, json& j) {
  const auto& R = rr.fit;
  const auto na = static_cast<Eigen::Index>(rr.axes);
  auto vecj = [&](const Eigen::Vector3d& v) {
    json x = json::array();
    for (Eigen::Index k = 0; k < na; ++k) x.push_back(v(k));
    return x;
  };
  j["unit"] = rr.unit;
  j["axes_measured"] = rr.axes;
  for (const auto& iv : R.intervals)
    j["static_intervals"].push_back({{"source", iv.source}, {"t_begin_s", iv.t_begin_s}, {"t_end_s", iv.t_end_s},
                                     {"samples", iv.samples}, {"mean", vecj(iv.mean)}, {"sem", vecj(iv.sem)},
                                     {"pose", iv.pose}, {"detected_pose", iv.detected_pose},
                                     {"dominant_fraction", iv.dominant_fraction}, {"used", iv.used}});
  for (std::size_t i = 0; i < R.poses.size(); ++i) {
    const auto& q = R.poses[i];
    const auto& c = R.checks[i];
    j["poses"].push_back({{"pose", q.pose}, {"source", q.source}, {"t_begin_s", q.t_begin_s}, {"t_end_s", q.t_end_s},
                          {"samples", q.samples}, {"intervals", q.merged.size()}, {"mean", vecj(q.mean)},
                          {"sem", vecj(q.sem)}, {"std", vecj(q.stdev)}, {"norm_g", jnum(c.norm_g)},
                          {"tilt_deg", jnum(c.tilt_deg)}, {"norm_g_tilt_corrected", jnum(c.norm_g_tilt_corrected)}});
  }
  for (int k = 0; k < rr.axes; ++k) {
    const auto& x = R.axis[static_cast<std::size_t>(k)];
    j["axes"].push_back({{"axis", kAxis[k]}, {"scale_per_g", x.scale_per_g}, {"scale_se_per_g", x.scale_se},
                         {"bias", x.bias}, {"bias_se", x.bias_se}, {"mps2_per_unit", rr.g / x.scale_per_g},
                         {"zero_g_minus_bias", jnum(x.zero_g_mismatch)}, {"zero_g_minus_bias_se", jnum(x.zero_g_mismatch_se)},
                         {"unit", rr.unit}});
  }
  for (std::size_t k = 0; k < R.axis_tilt_corrected.size(); ++k) {
    const auto& x = R.axis_tilt_corrected[k];
    j["axes_tilt_corrected"].push_back({{"axis", kAxis[k]}, {"scale_per_g", x.scale_per_g}, {"scale_se_per_g", x.scale_se},
                                        {"bias", x.bias}, {"bias_se", x.bias_se}, {"mps2_per_unit", rr.g / x.scale_per_g},
                                        {"unit", rr.unit}});
  }
  if (!R.axis_tilt_corrected.empty()) j["tilt_iterations"] = R.tilt_iterations;
  const auto& u = R.unused_check;
  if (u.intervals > 0)
    j["unused_interval_check"] = {{"intervals", u.intervals}, {"rms_mg", 1e3 * u.rms_g}, {"max_mg", 1e3 * u.max_g},
                                  {"rms_mg_tilt_corrected", 1e3 * u.rms_g_tilt_corrected},
                                  {"max_mg_tilt_corrected", 1e3 * u.max_g_tilt_corrected}};
  if (R.six) {
    const auto& s = *R.six;
    json M, C;
    for (int r = 0; r < 3; ++r) {
      M.push_back({s.M(r, 0), s.M(r, 1), s.M(r, 2)});
      C.push_back({s.cross_axis(r, 0), s.cross_axis(r, 1), s.cross_axis(r, 2)});
    }
    j["six_position"] = {{"M_per_g", M}, {"bias", {s.bias(0), s.bias(1), s.bias(2)}}, {"cross_axis", C},
                         {"rms_residual", s.rms_residual}, {"condition_number", s.condition_number}};
  }
  j["max_tilt_deg"] = rr.max_tilt_deg;
  for (const auto& n : R.notes) j["notes"].push_back(n);
  for (const auto& n : R.undetermined) j["undetermined"].push_back(n);
  for (const auto& f : rr.figures) j["figures"].push_back(f);
}

void print_poses(const app::TumbleRecordingsResult& rr) {
  const auto& R = rr.fit;
  const auto na = static_cast<Eigen::Index>(rr.axes);
  const std::string& unit = rr.unit;
  std::cout << fmt::format("static intervals found: {} ({} used); classification centre / 1 g per axis ({}):", R.intervals.size(),
                           std::count_if(R.intervals.begin(), R.intervals.end(), [](const auto& v) { return v.used; }), unit);
  for (Eigen::Index k = 0; k < na; ++k) std::cout << fmt::format(" {} {:.6g}/{:.6g}", kAxis[k], R.centre(k), R.one_g(k));
  std::cout << "\n";
  for (const auto& iv : R.intervals)
    if (!iv.used)
      std::cout << fmt::format("  not used: {} {:.2f}-{:.2f} s, {} samples, {} (dominant axis {:.3f} of 1 g)\n",
                               fs::path(iv.source).filename().string(), iv.t_begin_s, iv.t_end_s, iv.samples, iv.pose,
                               iv.dominant_fraction);
  std::cout << fmt::format("{:<5} {:>9} {:>9} {:>7}  {:<44} {:>7} {:>9}\n", "pose", "t0 (s)", "t1 (s)", "samples",
                           fmt::format("mean +- SE ({})", unit), "|a| (g)", "tilt");
  for (std::size_t i = 0; i < R.poses.size(); ++i) {
    const auto& q = R.poses[i];
    std::string m;
    for (Eigen::Index k = 0; k < na; ++k) m += fmt::format("{}{:.6g}+-{:.2g}", k ? " " : "", q.mean(k), q.sem(k));
    const bool chk = std::isfinite(R.checks[i].norm_g);
    std::cout << fmt::format("{:<5} {:>9.2f} {:>9.2f} {:>7}  {:<44} {:>7} {:>9}  [{}{}]\n", q.pose, q.t_begin_s,
                             q.t_end_s, q.samples, m, chk ? fmt::format("{:.4f}", R.checks[i].norm_g) : "n/a",
                             chk ? fmt::format("{:.2f} deg", R.checks[i].tilt_deg) : "n/a", q.source,
                             q.merged.size() > 1 ? fmt::format(", {} intervals", q.merged.size()) : "");
  }
}

void print_axes(const app::TumbleRecordingsResult& rr) {
  const auto& R = rr.fit;
  const std::string& unit = rr.unit;
  for (int k = 0; k < rr.axes; ++k) {
    const auto& x = R.axis[static_cast<std::size_t>(k)];
    if (!std::isfinite(x.scale_per_g)) {
      std::cout << fmt::format("axis {}: NOT DETERMINED (a pose is missing)\n", kAxis[k]);
      continue;
    }
    std::cout << fmt::format("axis {}: SF = {:.6g} +- {:.2g} {}/g (= {:.6g} m/s^2 per {} at g = {} m/s^2), bias = {:.6g} +- {:.2g} {}{}\n",
                             kAxis[k], x.scale_per_g, x.scale_se, unit, rr.g / x.scale_per_g, unit, rr.g, x.bias, x.bias_se, unit,
                             std::isfinite(x.zero_g_mismatch)
                                 ? fmt::format(", 0 g pose - bias = {:+.4g} +- {:.2g} {}", x.zero_g_mismatch, x.zero_g_mismatch_se, unit)
                                 : "");
  }
  for (std::size_t k = 0; k < R.axis_tilt_corrected.size(); ++k) {
    const auto& x = R.axis_tilt_corrected[k];
    std::cout << fmt::format("axis {} tilt-corrected ({} iterations, |f| = 1 g per pose): SF = {:.6g} +- {:.2g} {}/g (= {:.6g} m/s^2 per {}), bias = {:.6g} +- {:.2g} {}\n",
                             kAxis[k], R.tilt_iterations, x.scale_per_g, x.scale_se, unit, rr.g / x.scale_per_g, unit, x.bias, x.bias_se, unit);
  }
  const auto& u = R.unused_check;
  if (u.intervals > 0)
    std::cout << fmt::format("check on the {} static intervals not used: | |a| - 1 g | RMS {:.3f} mg (max {:.3f}) with the +-1 g formula, "
                             "{:.3f} mg (max {:.3f}) tilt-corrected\n", u.intervals, 1e3 * u.rms_g, 1e3 * u.max_g,
                             1e3 * u.rms_g_tilt_corrected, 1e3 * u.max_g_tilt_corrected);
  if (R.six) {
    const auto& s = *R.six;
    std::cout << fmt::format("six-position fit v = M f + b: residual RMS {:.3g} {}, condition number {:.3g}\n", s.rms_residual,
                             unit, s.condition_number);
    for (int r = 0; r < 3; ++r)
      std::cout << fmt::format("  M row {} ({}/g): {:12.6g} {:12.6g} {:12.6g}   cross-axis {:+.5f} {:+.5f} {:+.5f}\n", kAxis[r], unit,
                               s.M(r, 0), s.M(r, 1), s.M(r, 2), s.cross_axis(r, 0), s.cross_axis(r, 1), s.cross_axis(r, 2));
    std::cout << "  (cross-axis terms are relative to the pose directions: a misalignment only when the poses were set "
                 "against a reference face; with hand-held poses they carry the placement tilt)\n";
  }
  if (rr.max_tilt_deg > 2.0)
    std::cout << fmt::format("note: poses tilted by up to {:.2f} deg off their axis: the +-1 g formula reads SF low by up to "
                             "{:.3f} %\n", rr.max_tilt_deg, 100.0 * (1.0 - std::cos(units::deg_to_rad(rr.max_tilt_deg))));
  for (const auto& n : R.notes) std::cout << "note: " << n << "\n";
  for (const auto& n : R.undetermined) std::cout << "not determined: " << n << "\n";
  for (const auto& f : rr.figures) std::cout << "figure: " << f << "\n";
}

void add_options(CLI::App* c, app::TumbleRequest& q, std::string& acc_cols) {
  c->add_option("--plus", q.plus, "Readings with each axis at +1 g, one per axis (comma list)")->delimiter(',');
  c->add_option("--minus", q.minus, "Readings with each axis at -1 g, one per axis")->delimiter(',');
  c->add_option("--zero", q.zero, "Optional 0 g readings, one per axis")->delimiter(',');
  c->add_option("--unit", q.unit, "Unit of the readings/recordings, for printing (default V for readings; counts, g or units for recordings)");
  c->add_option("--plus-file", q.plus_file, "Recording with the --channel axis at +1 g, averaged whole (report 5.2.1; volts via --testbed)");
  c->add_option("--minus-file", q.minus_file, "Recording with the axis turned 180 deg (reading -1 g)");
  c->add_option("--channel", q.channel, "Channel of --plus-file/--minus-file (default acc_x_counts)");
  c->add_option("--points", q.points, "--plus-file/--minus-file: average only the first N samples (default all)")->check(CLI::PositiveNumber);
  c->add_option("--testbed", q.testbed, "--plus-file/--minus-file: test bed giving the ADC and data-sheet ranges (default testbed-2007)");
  c->add_option("--store", q.store, "--plus-file/--minus-file: save the result in this calibration store folder");
  c->add_option("--serial", q.serial, "Sensor/unit serial for --store ([A-Za-z0-9._-])");
  c->add_option("--position", q.positions, "Recording of one pose and the pose: FILE=+z means the z output is at its +1 g reading (specific force along +z; a gravity-reporting sensor such as the MPU6050 reads +1 g with the axis DOWN); 0 = gravity along an unmeasured axis (1-/2-axis). Repeatable");
  c->add_option("--recording", q.recordings, "Recording whose static intervals are assigned to poses by dominant axis and sign (one per pose, or one continuous tumble). Repeatable");
  c->add_option("--axes", q.axes, "Measured axes 1 (x), 2 (x,y) or 3 (default: number of --acc-cols, else 3)");
  c->add_option("--format", q.format, "Recording format: mpu6050 | csv | imu_tk | auto (default auto)");
  c->add_option("--acc-cols", acc_cols, "CSV accelerometer columns x[,y[,z]]");
  c->add_option("--t-col", q.t_col, "CSV time column, s (default t_s)");
  c->add_option("--threshold-multiplier", q.threshold_multiplier, "Static when the windowed variance measure < this x the reference level (default 6)");
  c->add_option("--window-s", q.window_s, "Variance window, s (default 1; use >= 3 s at the test bed's 6 Hz)");
  c->add_option("--min-static-s", q.min_static_s, "Shortest static interval kept, s (default 2)");
  c->add_option("--trim-s", q.trim_s, "Trimmed from both ends of every static interval, s (default 0.5)");
  c->add_option("--reference", q.reference, "Noise reference: quietest (percentile of the whole recording; default) | initial (first --init-interval-s, imu_tk)");
  c->add_option("--quiet-percentile", q.quiet_percentile, "Percentile of the windowed measure used as the quiet level, % (default 10)");
  c->add_option("--init-interval-s", q.init_interval_s, "Initial still interval for --reference initial, s (default 10)");
  c->add_option("--duplicates", q.duplicates, "Same pose in several intervals/files: error (default) | merge | longest | aligned (closest to the axis)");
  c->add_option("--max-tilt-deg", q.max_tilt_deg, "Largest tilt off an axis for a pose, deg (default 25)");
  c->add_option("--nominal-bias", q.nominal_bias, "Prior zero reading for classification, output units (1 or 3 values; default 0 for readings in g, else the median of the interval means)")->delimiter(',');
  c->add_option("--nominal-scale-per-g", q.nominal_scale_per_g, "Prior sensitivity for classification, output units per g (1 or 3 values; default 1 for readings in g, else the largest deviation from the centre)")->delimiter(',');
  c->add_option("--g", q.g, "Local gravity for the m/s^2-per-unit equivalent of SF, m/s^2 (default 9.80665)");
  c->add_option("--plot", q.plot_dir, "Write tumble_intervals.png (recordings with their static intervals) here");
  c->add_flag("--partial", q.partial, "Calibrate the axes that have both poses and report the others as not determined (default: a missing pose is an error)");
}

const CalibSubcommand sub{20, [](CLI::App& calib) {
  struct A {
    app::TumbleRequest q;
    std::string acc_cols;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto* c = calib.add_subcommand("tumble",
                                 "+-1 g tumble (1-3 axes), SF = (V+g - V-g)/2, B = (V+g + V-g)/2: from readings, from one recording "
                                 "per pose (--plus-file/--minus-file), or from recordings with static intervals detected; "
                                 "six-position cross-axis fit");
  add_options(c, a->q, a->acc_cols);
  c->add_flag("--json", a->as_json, "JSON output");
  c->callback([a] {
    a->q.acc_cols = split_list(a->acc_cols);
    a->q.progress = stderr_progress();
    const auto r = run_request({{"positions", "--position"}, {"recordings", "--recording"}, {"plot_dir", "--plot"}}, [&] { return app::calib_tumble(a->q); });
    if (r.files) {
      files_out(*r.files, a->as_json);
      return;
    }
    json j;
    if (r.readings) readings_out(*r.readings, a->as_json, j);
    if (r.recordings) {
      recordings_json(*r.recordings, j);
      if (!a->as_json) {
        print_poses(*r.recordings);
        print_axes(*r.recordings);
      }
    }
    if (a->as_json) std::cout << j.dump(2) << "\n";
  });
}};

}  // namespace
}  // namespace calib_tumble_command
}  // namespace memsnav::cli::calib
