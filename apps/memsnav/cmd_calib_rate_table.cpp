// `memsnav calib rate-table FILE --col C`: gyro rate-table calibration from the plateaus of one
// recording (app::calib_rate_table).
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "calib_cli.hpp"
#include "memsnav/app/calib_rate_table.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::cli::calib {
namespace calib_rate_table_command {
namespace {

using nlohmann::json;
using units::deg_to_rad;
using units::rad_to_deg;

json result_json(const app::RateTableRequest& q, const app::RateTableJobResult& r) {
  const auto& res = r.fit;
  const auto& pl = r.plateaus;
  const double k = deg_to_rad(1.0);  // per rad/s -> per deg/s
  json j;
  j["source"] = q.file;
  j["output_unit"] = r.unit;
  j["sf_per_dps"] = res.sf_per_radps * k;
  j["bias"] = res.bias;
  j["sf_pos_per_dps"] = std::isfinite(res.sf_pos_per_radps) ? json(res.sf_pos_per_radps * k) : json();
  j["sf_neg_per_dps"] = std::isfinite(res.sf_neg_per_radps) ? json(res.sf_neg_per_radps * k) : json();
  j["asymmetry_pct"] = std::isfinite(res.asymmetry_pct) ? json(res.asymmetry_pct) : json();
  j["max_nonlinearity_pct_fs"] = res.max_nonlinearity_pct_fs;
  j["full_scale_dps"] = rad_to_deg(res.full_scale_radps);
  if (res.has_g) {
    j["g_sensitivity_per_mps2"] = res.g_sensitivity_per_mps2;
    j["g_sensitivity_dps_per_g"] = rad_to_deg(res.g_sensitivity_radps_per_mps2) * units::kStandardGravity;
  }
  for (std::size_t i = 0; i < pl.size(); ++i)
    j["plateaus"].push_back({{"t_begin_s", pl[i].t_begin_s}, {"t_end_s", pl[i].t_end_s}, {"rate_dps", rad_to_deg(pl[i].rate_radps)},
                             {"mean", pl[i].mean}, {"std", pl[i].std}, {"residual", res.residual[i]},
                             {"linearity_pct_fs", res.linearity_pct_fs[i]}});
  for (const auto& f : r.figures) j["figures"].push_back(f);
  return j;
}

void print_text(const app::RateTableJobResult& r, const json& j) {
  const auto& res = r.fit;
  const auto& pl = r.plateaus;
  const std::string& unit = r.unit;
  const double k = deg_to_rad(1.0);
  for (std::size_t i = 0; i < pl.size(); ++i)
    std::cout << fmt::format("plateau {:2d}: {:8.2f}-{:8.2f} s  rate {:+8.2f} deg/s  mean {:.6f} {}  std {:.2e}  residual {:+.3f} % FS\n", i,
                             pl[i].t_begin_s, pl[i].t_end_s, rad_to_deg(pl[i].rate_radps), pl[i].mean, unit, pl[i].std,
                             res.linearity_pct_fs[i]);
  std::cout << fmt::format("sensitivity {:.6g} {}/(deg/s), bias {:.6g} {}\n", res.sf_per_radps * k, unit, res.bias, unit);
  if (std::isfinite(res.asymmetry_pct))
    std::cout << fmt::format("SF+ {:.6g}  SF- {:.6g} {}/(deg/s), asymmetry {:+.3f} %\n", res.sf_pos_per_radps * k,
                             res.sf_neg_per_radps * k, unit, res.asymmetry_pct);
  std::cout << fmt::format("max nonlinearity {:.3f} % FS (FS {:.1f} deg/s)\n", res.max_nonlinearity_pct_fs, rad_to_deg(res.full_scale_radps));
  if (res.has_g)
    std::cout << fmt::format("g-sensitivity {:.4g} {}/(m/s^2) = {:.4g} (deg/s)/g\n", res.g_sensitivity_per_mps2, unit,
                             j["g_sensitivity_dps_per_g"].get<double>());
}

const CalibSubcommand sub{50, [](CLI::App& calib) {
  struct A {
    app::RateTableRequest q;
    bool as_json = false;
  };
  auto a = std::make_shared<A>();
  auto& q = a->q;
  auto* c = calib.add_subcommand("rate-table", "Gyro rate-table calibration: plateaus, sensitivity, +- asymmetry, linearity, g-sensitivity");
  c->add_option("file", q.file, "CSV recording")->required();
  c->add_option("--col", q.col, "Gyro output column (counts or V)")->required();
  c->add_option("--t-col", q.t_col, "Time column, s (default t_s)");
  c->add_option("--rates", q.rates_dps, "Commanded rates in plateau order, deg/s (comma list)")->delimiter(',');
  c->add_option("--nominal-mV-per-dps", q.nominal_mV_per_dps, "Assign rates from a nominal sensitivity, mV/(deg/s)");
  c->add_option("--rate-step-dps", q.rate_step_dps, "Rate grid for nominal assignment, deg/s");
  c->add_option("--zero-output-V", q.zero_output_V, "Output closest to zero rate for nominal assignment, V (default 2.5)");
  c->add_option("--volts-per-count", q.volts_per_count, "Convert counts to V (e.g. 5/1023 = 0.0048876)");
  c->add_option("--accel-col", q.accel_col, "Specific force along the tilt, m/s^2, for g-sensitivity");
  c->add_option("--fs-dps", q.fs_dps, "Full scale for % FS, deg/s (default max |rate|)");
  c->add_option("--window-s", q.window_s, "Plateau std window, s (default 1)");
  c->add_option("--threshold-multiplier", q.threshold_multiplier, "Plateau when window std < this x noise floor (default 3)");
  c->add_option("--min-plateau-s", q.min_plateau_s, "Shortest plateau, s (default 3)");
  c->add_option("--trim-s", q.trim_s, "Trim at both ends of a plateau, s (default 0.5)");
  c->add_option("--plot", q.plot_dir, "Write rate_table.png here");
  c->add_flag("--json", a->as_json, "JSON output");
  c->callback([a] {
    a->q.progress = stderr_progress();
    const auto r = run_request({{"rates_dps", "--rates"}, {"plot_dir", "--plot"}, {"nominal_mV_per_dps", "--nominal-mV-per-dps"}},
                                 [&] { return app::calib_rate_table(a->q); });
    const json j = result_json(a->q, r);
    if (a->as_json) std::cout << j.dump(2) << "\n";
    else print_text(r, j);
  });
}};

}  // namespace
}  // namespace calib_rate_table_command
}  // namespace memsnav::cli::calib
