#include "memsnav/app/calib_rate_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "memsnav/core/units.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/app/calib_input.hpp"
#include "memsnav/core/time.hpp"

namespace fs = std::filesystem;
using memsnav::units::deg_to_rad;
using memsnav::units::rad_to_deg;

namespace memsnav::app {
namespace {

std::string plot(const RateTableRequest& q, const RateTableJobResult& r, const std::vector<double>& rates,
                 const std::vector<double>& means) {
  fs::create_directories(q.plot_dir);
  const auto& res = r.fit;
  const double k = deg_to_rad(1.0);  // per rad/s -> per deg/s
  io::PlotSeries pts{"plateau means", {}, {}, "points", {}, {}, "pt 7 ps 1.5"};
  io::PlotSeries fit{"least-squares line", {}, {}, "lines", {}, {}, "lc rgb '#cc0000'"};
  io::PlotSeries lin{"residual", {}, {}, "linespoints", {}, {}, "pt 7"};
  std::vector<std::size_t> idx(r.plateaus.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t p, std::size_t s) { return rates[p] < rates[s]; });
  for (auto i : idx) {
    pts.x.push_back(rad_to_deg(rates[i]));
    pts.y.push_back(means[i]);
    fit.x.push_back(rad_to_deg(rates[i]));
    fit.y.push_back(res.bias + res.sf_per_radps * rates[i]);
    lin.x.push_back(rad_to_deg(rates[i]));
    lin.y.push_back(res.linearity_pct_fs[i]);
  }
  io::PlotSpec p1{io::plot_text(fmt::format("Rate table: SF {:.4g} {}/(deg/s), asymmetry {:.3g} %", res.sf_per_radps * k, r.unit,
                                            res.asymmetry_pct)),
                  io::plot_text(q.file), "commanded rate (deg/s)", "output (" + r.unit + ")", false, false, false, "top left",
                  {pts, fit}};
  io::PlotSpec p2{"Linearity residual", io::plot_text(q.file), "commanded rate (deg/s)", "residual (% FS)", false, false, false,
                  "top left", {lin}};
  const auto f = fs::path(q.plot_dir) / "rate_table.png";
  io::write_plot_grid(f, {p1, p2}, 2, 1, 1100, 900);
  return f.string();
}

}  // namespace

RateTableJobResult calib_rate_table(const RateTableRequest& q) {
  std::vector<std::string> chans{q.col};
  if (!q.accel_col.empty()) chans.push_back(q.accel_col);
  const io::ChannelData data = read_table_channels(q.file, chans, q.t_col);
  const std::size_t n = data.data.rows();
  const bool ia = !q.accel_col.empty();
  std::vector<double> t(n), y(n), acc;
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = ns_to_seconds(data.data.t_ns[i]);
    const double v = data.data.values[0][i];
    y[i] = q.volts_per_count > 0 ? v * q.volts_per_count : v;
  }
  if (ia) acc = data.data.values[1];
  RateTableJobResult r;
  r.unit = q.volts_per_count > 0 ? "V" : q.col + " units";
  calib::PlateauOptions po;
  po.window_s = q.window_s;
  po.threshold_multiplier = q.threshold_multiplier;
  po.min_duration_s = q.min_plateau_s;
  po.trim_s = q.trim_s;
  po.source_name = q.file;
  r.plateaus = calib::detect_rate_plateaus(t, y, po);
  auto& pl = r.plateaus;
  if (q.progress) q.progress(fmt::format("calib rate-table: {} plateaus in {}", pl.size(), q.file), 0, 0);
  if (!q.rates_dps.empty()) {
    std::vector<double> rr;
    for (double d : q.rates_dps) rr.push_back(deg_to_rad(d));
    calib::assign_rates(pl, rr, q.file);
  } else {
    if (!(q.nominal_mV_per_dps != 0.0) || !(q.rate_step_dps > 0.0))
      throw RequestError("rates_dps", "give the rates, or a nominal sensitivity and rate step to assign them");
    const double nominal = q.nominal_mV_per_dps * 1e-3 / deg_to_rad(1.0);  // V per rad/s
    if (r.unit != "V") throw RequestError("volts_per_count", "assignment from a nominal sensitivity needs the output in V");
    const double zero = std::isfinite(q.zero_output_V) ? q.zero_output_V : 2.5;
    calib::assign_rates_nominal(pl, nominal, deg_to_rad(q.rate_step_dps), zero, q.file);
  }
  std::vector<double> rates, means, fsp;
  for (const auto& p : pl) {
    rates.push_back(p.rate_radps);
    means.push_back(p.mean);
    if (ia) {
      double sum = 0.0;
      for (std::size_t i = p.interval.begin; i < p.interval.end; ++i) sum += acc[i];
      fsp.push_back(sum / static_cast<double>(p.interval.size()));
    }
  }
  r.fit = calib::fit_rate_table(rates, means, fsp, deg_to_rad(q.fs_dps), q.file);
  if (!q.plot_dir.empty()) r.figures.push_back(plot(q, r, rates, means));
  return r;
}

}  // namespace memsnav::app
