// Figures of `memsnav experiment` (gnuplot through io/plot): trajectories, sensors, error growth and
// final-error histograms, one file per figure.
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "memsnav/io/experiment_report.hpp"
#include "memsnav/io/plot.hpp"

namespace memsnav::io {
namespace fs = std::filesystem;
using experiment::Result;

namespace {

std::string subtitle(const Result& r) {
  return fmt::format("seed {}, profile {}, {} runs, method {}", r.seed, r.profile, r.runs, r.method);
}

PlotSeries histogram(const std::vector<double>& v, const std::string& title, const std::string& extra) {
  PlotSeries s;
  s.title = title;
  s.style = "boxes";
  s.extra = extra;
  if (v.empty()) return s;
  double lo = *std::min_element(v.begin(), v.end()), hi = *std::max_element(v.begin(), v.end());
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  const std::size_t bins = std::clamp<std::size_t>(static_cast<std::size_t>(std::sqrt(static_cast<double>(v.size())) * 1.5), 5, 40);
  const double w = (hi - lo) / static_cast<double>(bins);
  std::vector<double> count(bins, 0.0);
  for (double x : v) {
    auto b = static_cast<std::size_t>((x - lo) / w);
    count[std::min(b, bins - 1)] += 1.0;
  }
  // Empty bins on both sides so that gnuplot's autoscale shows the outer boxes whole.
  s.x.push_back(lo - 0.5 * w);
  s.y.push_back(0.0);
  for (std::size_t b = 0; b < bins; ++b) {
    s.x.push_back(lo + (static_cast<double>(b) + 0.5) * w);
    s.y.push_back(count[b]);
  }
  s.x.push_back(hi + 0.5 * w);
  s.y.push_back(0.0);
  return s;
}

const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

}  // namespace

std::vector<fs::path> write_experiment_figures(const fs::path& dir, const Result& r, const std::string& ext) {
  fs::create_directories(dir);
  std::vector<fs::path> out;
  const std::string sub = subtitle(r);
  const std::string base = r.experiment;

  // 1. Trajectories (a few runs + truth); heading for the rotary stage.
  if (!r.traces.empty()) {
    PlotSpec sp;
    sp.subtitle = sub;
    if (r.experiment == "rotary") {
      sp.title = "Rotary stage: heading of a few runs and truth";
      sp.xlabel = "time since data start (s)";
      sp.ylabel = "heading, clockwise positive (deg)";
      for (std::size_t i = 0; i < r.traces.size(); ++i) {
        const auto& t = r.traces[i];
        sp.series.push_back({fmt::format("run {} estimate", t.run + 1), t.t_s, t.heading_deg, "lines", {}, {},
                             fmt::format("lw 1.5 lc rgb '{}'", kColours[i % 8])});
        sp.series.push_back({fmt::format("run {} truth", t.run + 1), t.t_s, t.true_heading_deg, "lines", {}, {},
                             fmt::format("lw 1 dt 2 lc rgb '{}'", kColours[i % 8])});
      }
    }
    const fs::path p = dir / (base + "_trajectories" + ext);
    if (r.experiment == "rotary") {
      write_plot(p, sp, 1000, 800);
    } else {
      // One panel per case, so that small and large errors are each readable.
      std::vector<std::string> cases;
      for (const auto& t : r.traces)
        if (std::find(cases.begin(), cases.end(), t.case_name) == cases.end()) cases.push_back(t.case_name);
      std::vector<PlotSpec> panels;
      for (const auto& cn : cases) {
        PlotSpec pk;
        pk.title = r.experiment + " / " + cn + ": runs (solid), truth (dashed)";
        pk.subtitle = sub;
        pk.xlabel = "y, initial right (m)";
        pk.ylabel = "x, initial forward (m)";
        pk.equal_axes = r.experiment != "track-1d";  // 1-D moves: equal axes would squash the cross axis
        pk.key = "outside right top";
        std::size_t i = 0;
        const experiment::Trace* first = nullptr;
        for (const auto& t : r.traces) {
          if (t.case_name != cn) continue;
          if (!first) first = &t;
          pk.series.push_back({fmt::format("run {}", t.run + 1), t.y_m, t.x_m, "lines", {}, {},
                               fmt::format("lw 1.5 lc rgb '{}'", kColours[i++ % 8])});
        }
        pk.series.push_back({"truth", first->true_y_m, first->true_x_m, "linespoints", {}, {},
                             "lw 2.5 dt 2 pt 7 ps 0.6 pi 40 lc rgb 'black'"});
        panels.push_back(std::move(pk));
      }
      const int cols = panels.size() > 1 ? 2 : 1;
      const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
      write_plot_grid(p, panels, rows, cols, cols == 1 ? 1000 : 1600, std::max(700, 650 * rows));
    }
    out.push_back(p);

    // 2. Sensor time series of one run.
    const auto& t = r.traces.front();
    std::vector<PlotSpec> panels(3);
    const char* names[] = {"acc_x_counts", "acc_y_counts", "gyro_z_counts"};
    const char* words[] = {"accelerometer X", "accelerometer Y", "gyro (yaw)"};
    const std::vector<double>* vals[] = {&t.acc_x_counts, &t.acc_y_counts, &t.gyro_counts};
    for (int k = 0; k < 3; ++k) {
      auto& pk = panels[static_cast<std::size_t>(k)];
      pk.title = fmt::format("{}: raw {} output of run {} ({})", r.experiment, words[k], t.run + 1, t.case_name);
      pk.subtitle = sub;
      pk.xlabel = "time since data start (s)";
      pk.ylabel = std::string(names[k]) + " (ADC counts)";
      pk.key = "top right";
      pk.series.push_back({names[k], t.t_s, *vals[k], "linespoints", {}, {},
                           fmt::format("pt 7 ps 0.4 lc rgb '{}'", kColours[k])});
    }
    const fs::path p2 = dir / (base + "_sensors" + ext);
    write_plot_grid(p2, panels, 3, 1, 1200, 1000);
    out.push_back(p2);
  }

  // 3. Error growth: Monte Carlo spread against time beside the theory curves.
  if (!r.envelopes.empty()) {
    std::vector<PlotSpec> panels;
    for (const auto& e : r.envelopes) {
      for (int which = 0; which < 2; ++which) {
        PlotSpec sp;
        const bool x = which == 0;
        sp.title = fmt::format("{} / {}: {} error", r.experiment, e.case_name, x ? "X position" : "heading");
        sp.subtitle = sub;
        sp.xlabel = "time since data start (s)";
        sp.ylabel = x ? "X error (m)" : "heading error (deg)";
        const auto& sd = x ? e.x_std_m : e.heading_std_deg;
        const auto& p05 = x ? e.x_p05_m : e.heading_p05_deg;
        const auto& p95 = x ? e.x_p95_m : e.heading_p95_deg;
        std::vector<double> msd;
        for (double v : sd) msd.push_back(-v);
        sp.series.push_back({"MC 5 % / 95 % percentiles", e.t_s, p05, "lines", {}, {}, "lw 1 lc rgb '#999999'"});
        sp.series.push_back({"", e.t_s, p95, "lines", {}, {}, "lw 1 lc rgb '#999999'"});
        sp.series.push_back({"MC +-1 std", e.t_s, sd, "lines", {}, {}, "lw 2.5 lc rgb '#1f77b4'"});
        sp.series.push_back({"", e.t_s, msd, "lines", {}, {}, "lw 2.5 lc rgb '#1f77b4'"});
        const auto& th = x ? e.theory_x_sigma_m : e.theory_heading_sigma_deg;
        const auto& tw = x ? e.theory_x_white_m : e.theory_heading_white_deg;
        if (!x && !th.empty() && r.experiment == "rotary") sp.title += " (theory: noise only, no scale factor)";
        if (!th.empty()) {
          std::vector<double> m1;
          for (double v : th) m1.push_back(-v);
          sp.series.push_back({"theory +-sigma: white + bias instability + spikes (+ quantisation)", e.t_s, th, "lines", {}, {}, "lw 2 dt 2 lc rgb '#d62728'"});
          sp.series.push_back({"", e.t_s, m1, "lines", {}, {}, "lw 2 dt 2 lc rgb '#d62728'"});
          std::vector<double> m2;
          for (double v : tw) m2.push_back(-v);
          sp.series.push_back({"theory +-sigma, datasheet white noise only", e.t_s, tw, "lines", {}, {}, "lw 2 dt 3 lc rgb '#2ca02c'"});
          sp.series.push_back({"", e.t_s, m2, "lines", {}, {}, "lw 2 dt 3 lc rgb '#2ca02c'"});
        }
        panels.push_back(std::move(sp));
      }
    }
    const fs::path p = dir / (base + "_error_growth" + ext);
    const int rows = static_cast<int>(r.envelopes.size());
    write_plot_grid(p, panels, rows, 2, 1600, std::max(500, 450 * rows));
    out.push_back(p);
  }

  // 4. Histograms of final error.
  {
    std::vector<PlotSpec> panels;
    for (const auto& c : r.cases) {
      for (const auto& m : c.metrics) {
        const bool wanted = m.key == "x_final_m" || m.key == "y_final_m" || m.key == "heading_final_deg" ||
                            m.key == "error_deg" || m.key == "along_error_m" || m.key == "final_error_m" ||
                            m.key == "acc_x_sensitivity_mV_per_g" || m.key == "gyro_sensitivity_mV_per_dps" ||
                            m.key == "acc_x_zero_ave_V" || m.key == "gyro_null_V" || m.key == "acc_x_bias_difference_mV";
        if (!wanted) continue;
        PlotSpec sp;
        sp.title = fmt::format("{} / {}: {}", r.experiment, c.name, m.label);
        sp.subtitle = sub;
        sp.xlabel = m.label + " (" + m.unit + ")";
        sp.ylabel = "runs per bin (count)";
        sp.key = "top right";
        sp.series.push_back(histogram(m.values, fmt::format("{} runs", m.values.size()), "fs solid 0.5 lc rgb '#1f77b4'"));
        panels.push_back(std::move(sp));
      }
    }
    if (!panels.empty()) {
      const int cols = panels.size() >= 3 ? 3 : static_cast<int>(panels.size());
      const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
      const fs::path p = dir / (base + "_final_error_hist" + ext);
      write_plot_grid(p, panels, rows, cols, 600 * cols, 420 * rows + 80);
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace memsnav::io
