// `memsnav calib thermal FILE... --col C --temp-col T`: bias (and sensitivity) vs temperature from one
// sweep or pooled static intervals (app::calib_thermal). Exit 2 when the pooled span cannot determine
// a coefficient.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "command.hpp"
#include "memsnav/app/calib_thermal.hpp"
#include "memsnav/core/units.hpp"

namespace fs = std::filesystem;

namespace memsnav::cli::calib {
namespace calib_thermal_command {
namespace {

using nlohmann::json;

json column_json(const app::ThermalPooledColumn& col) {
  const auto& f = col.fit;
  json jc;
  jc["column"] = col.name;
  for (const auto& p : col.points)
    jc["intervals"].push_back({{"source", p.source}, {"t_begin_s", p.t_begin_s}, {"t_end_s", p.t_end_s}, {"samples", p.samples},
                               {"T_K", p.T_K}, {"mean", p.y}, {"sem", p.y_sem}});
  jc["points"] = f.points;
  jc["T_min_K"] = f.T_min_K;
  jc["T_max_K"] = f.T_max_K;
  jc["span_K"] = f.span_K;
  jc["T_ref_K"] = f.T_ref_K;
  jc["order"] = f.order;
  jc["determined"] = f.determined;
  jc["verdict"] = f.verdict;
  jc["rms_before"] = f.rms_before;
  for (Eigen::Index k = 0; k < f.coeff_se.size(); ++k) jc["coeff_se_per_K^k"].push_back(f.coeff_se(k));
  if (f.determined) {
    for (Eigen::Index k = 0; k < f.coeffs.size(); ++k) jc["coeffs_per_K^k"].push_back(f.coeffs(k));
    jc["rms_after"] = f.rms_after;
  }
  return jc;
}

void column_text(const app::ThermalPooledColumn& col, std::size_t files, double min_span_K) {
  const auto& f = col.fit;
  std::cout << fmt::format("{}: {} points (static intervals, or their --segment-s pieces) from {} file(s)\n", col.name, col.points.size(), files);
  std::cout << fmt::format("  {:<48} {:>8} {:>8} {:>7} {:>9}  {}\n", "file", "t0 (s)", "t1 (s)", "samples", "T (degC)",
                           "mean +- SE (" + col.name + ")");
  for (const auto& p : col.points) {
    const fs::path fp(p.source);
    std::cout << fmt::format("  {:<48} {:>8.2f} {:>8.2f} {:>7} {:>9.3f}  {:.5f} +- {:.5f}\n",
                             (fp.parent_path().filename() / fp.filename()).string(), p.t_begin_s, p.t_end_s, p.samples,
                             units::K_to_degC(p.T_K), p.y, p.y_sem);
  }
  std::cout << fmt::format("  temperature span {:.3f} K ({:.3f} .. {:.3f} degC); scatter of the interval means about their mean: "
                           "{:.5f} (RMS)\n", f.span_K, units::K_to_degC(f.T_min_K), units::K_to_degC(f.T_max_K), f.rms_before);
  if (f.determined) {
    std::cout << fmt::format("  fit order {} in powers of (T - {:.3f} K):", f.order, f.T_ref_K);
    for (Eigen::Index k = 0; k < f.coeffs.size(); ++k)
      std::cout << fmt::format(" c{} = {:.6g} +- {:.2g} per K^{}", k, f.coeffs(k), f.coeff_se(k), k);
    std::cout << fmt::format("\n  residual of the interval means: RMS {:.5f} before (constant) -> {:.5f} after compensation\n",
                             f.rms_before, f.rms_after);
  } else {
    std::cout << fmt::format("  NOT DETERMINED: the temperature span {:.3f} K is {} (--min-span-K {}); the linear coefficient's "
                             "standard error from these {} points is {}; no temperature coefficient is reported\n",
                             f.span_K, f.span_K < min_span_K ? "below the span needed" : "enough but no degrees of freedom are left",
                             min_span_K, f.points,
                             f.coeff_se.size() > 1 ? fmt::format("{:.3g} {} per K", f.coeff_se(1), col.name) : std::string("n/a (order 0)"));
  }
}

void print_pooled(const app::ThermalRequest& q, const app::ThermalJobResult& r, bool as_json) {
  json j;
  j["mode"] = "pooled static intervals";
  j["files"] = q.files;
  for (const auto& s : r.files_without_static_interval) j["files_without_static_interval"].push_back(s);
  for (const auto& col : r.columns) {
    j["columns"].push_back(column_json(col));
    if (!as_json) column_text(col, q.files.size(), q.min_span_K);
  }
  for (const auto& f : r.figures) {
    j["figures"].push_back(f);
    if (!as_json) std::cout << "figure: " << f << "\n";
  }
  if (as_json) std::cout << j.dump(2) << "\n";
  if (!r.all_determined) {
    std::cerr << "memsnav: the temperature span of these recordings cannot determine a temperature coefficient (see above)\n";
    set_exit_code(kExitBadInput);
  }
}

void print_sweep(const app::ThermalRequest& q, const app::ThermalJobResult& r, bool as_json) {
  const auto& f = r.sweep->fit;
  if (as_json) {
    json j;
    j["source"] = q.files.front();
    j["samples"] = r.sweep->samples;
    j["T_min_K"] = f.T_min_K;
    j["T_max_K"] = f.T_max_K;
    j["T_ref_K"] = f.T_ref_K;
    j["T_half_K"] = f.T_half_K;
    j["model"] = "y = sum b_k x^k + u sum s_k x^k, x = (T - T_ref)/T_half";
    for (Eigen::Index i = 0; i < f.bias_coeffs.size(); ++i) j["bias_coeffs"].push_back(f.bias_coeffs(i));
    for (Eigen::Index i = 0; i < f.sf_coeffs.size(); ++i) j["sf_coeffs_per_radps"].push_back(f.sf_coeffs(i));
    j["rms_before"] = f.rms_before;
    j["rms_after"] = f.rms_after;
    if (f.bias_coeffs.size() > 1) j["bias_slope_at_T_ref_per_K"] = f.bias_coeffs(1) / f.T_half_K;
    j["max_before"] = f.max_before;
    j["max_after"] = f.max_after;
    for (const auto& fig : r.figures) j["figures"].push_back(fig);
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{} samples, temperature {:.2f} .. {:.2f} K ({:.2f} .. {:.2f} degC)\n", r.sweep->samples, f.T_min_K, f.T_max_K,
                           units::K_to_degC(f.T_min_K), units::K_to_degC(f.T_max_K));
  std::cout << "bias coefficients (output units, powers of x = (T - " << fmt::format("{:.2f}", f.T_ref_K) << " K)/"
            << fmt::format("{:.2f}", f.T_half_K) << " K):";
  for (Eigen::Index i = 0; i < f.bias_coeffs.size(); ++i) std::cout << fmt::format(" {:.6g}", f.bias_coeffs(i));
  std::cout << "\n";
  if (f.sf_coeffs.size()) {
    std::cout << "sensitivity coefficients (output units per rad/s):";
    for (Eigen::Index i = 0; i < f.sf_coeffs.size(); ++i) std::cout << fmt::format(" {:.6g}", f.sf_coeffs(i));
    std::cout << "\n";
  }
  std::cout << fmt::format("bias at T_min / T_ref / T_max: {:.6g} / {:.6g} / {:.6g}\n", f.bias_at(f.T_min_K), f.bias_at(f.T_ref_K),
                           f.bias_at(f.T_max_K));
  if (f.bias_coeffs.size() > 1)
    std::cout << fmt::format("bias slope at T_ref: {:.6g} output units per K\n", f.bias_coeffs(1) / f.T_half_K);
  std::cout << fmt::format("residual RMS before {:.4g}, after {:.4g} (max {:.4g} -> {:.4g}) output units\n", f.rms_before,
                           f.rms_after, f.max_before, f.max_after);
}

const CalibSubcommand sub{70, [](CLI::App& calib) {
  struct A {
    app::ThermalRequest q;
    std::string cols, detect_cols;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("thermal", "Fit bias (and sensitivity) vs temperature: one temperature-swept recording, or the static intervals of several recordings pooled");
  c->add_option("files", q.files, "CSV recording(s); more than one (or --static) pools their static intervals")->required();
  c->add_option("--col", a->cols, "Sensor output column (pooled mode: comma list, each fitted separately)")->required();
  c->add_flag("--static", q.pooled, "Pooled mode also for one file: fit the means of its static intervals");
  c->add_option("--detect-cols", a->detect_cols, "Pooled mode: 1-3 columns for static detection (default the --col columns)");
  c->add_option("--t-col", q.t_col, "Pooled mode: time column, s (default t_s, or sec when there is no t_s)");
  c->add_option("--threshold-multiplier", q.threshold_multiplier, "Pooled mode: static when the windowed variance < this x the quietest level (default 6)");
  c->add_option("--window-s", q.window_s, "Pooled mode: variance window, s (default 1)");
  c->add_option("--min-static-s", q.min_static_s, "Pooled mode: shortest static interval, s (default 5)");
  c->add_option("--trim-s", q.trim_s, "Pooled mode: trimmed from both ends of an interval, s (default 0.5)");
  c->add_option("--segment-s", q.segment_s, "Pooled mode: split static intervals into points of about this length, s (default 0 = one point per interval)");
  c->add_option("--quiet-percentile", q.quiet_percentile, "Pooled mode: percentile of the windowed variance taken as the quiet level, % (default 10)");
  c->add_option("--temp-col", q.temp_col, "Temperature column (gyro TEMP pin or temp_C)")->required();
  c->add_option("--temp-unit", q.temp_unit, "V | counts (TEMP pin via --profile) | degC | K (default V)");
  c->add_option("--profile", q.profile, "Profile with temperature_sensor for V/counts (default adxrs150)");
  c->add_option("--volts-per-count", q.volts_per_count, "ADC V per count for --temp-unit counts (default 5/1023)");
  c->add_option("--output-scale", q.output_scale, "Multiply the output column by this (e.g. V per count; default 1)");
  c->add_option("--input-col", q.input_col, "Applied rate column (rate table), for the sensitivity fit");
  c->add_option("--input-unit", q.input_unit, "dps | radps (default dps)");
  c->add_option("--order", q.order, "Bias polynomial order (default 2; pooled mode 0..3)");
  c->add_option("--sf-order", q.sf_order, "Sensitivity polynomial order (default 1)");
  c->add_option("--min-span-K", q.min_span_K, "Smallest temperature span accepted, K (default 5)");
  c->add_option("--decimate", q.decimate, "Use every N-th sample (default 1)");
  c->add_option("--plot", q.plot_dir, "Write thermal.png (pooled: thermal_pooled.png) here");
  c->add_flag("--json", a->as_json, "JSON output");
  c->callback([a] {
    a->q.cols = split_list(a->cols);
    a->q.detect_cols = split_list(a->detect_cols);
    a->q.progress = stderr_progress();
    const auto r = run_request({{"cols", "--col"}, {"pooled", "--static"}, {"files", "FILE"}, {"min_span_K", "--min-span-K"}},
                                 [&] { return app::calib_thermal(a->q); });
    if (r.pooled()) print_pooled(a->q, r, a->as_json);
    else print_sweep(a->q, r, a->as_json);
  });
}};

}  // namespace
}  // namespace calib_thermal_command
}  // namespace memsnav::cli::calib
