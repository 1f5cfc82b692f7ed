#include "memsnav/app/calib_thermal.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/calib/static_detect.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace fs = std::filesystem;

namespace memsnav::app {
namespace {

using TempSensor = std::optional<sensor::TemperatureSensor>;

double to_K(const ThermalRequest& q, const TempSensor& ts, double v) {
  if (q.temp_unit == "counts") return calib::temperature_from_volts(*ts, v * q.volts_per_count);
  if (q.temp_unit == "V") return calib::temperature_from_volts(*ts, v);
  if (q.temp_unit == "degC") return units::degC_to_K(v);
  return v;
}

struct FileData {
  std::string file;
  std::vector<double> t, T;
  std::vector<std::vector<double>> y;
  std::vector<Eigen::Vector3d> det;
};

FileData read_pooled(const ThermalRequest& q, const TempSensor& ts, const std::string& file,
                     const std::vector<std::string>& dcols) {
  FileData fd;
  fd.file = file;
  // One read of the distinct columns needed (output, temperature, detection may overlap).
  std::vector<std::string> names;
  const auto slot = [&](const std::string& c) {
    const auto it = std::find(names.begin(), names.end(), c);
    if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
    names.push_back(c);
    return names.size() - 1;
  };
  const std::size_t iT = slot(q.temp_col);
  std::vector<std::size_t> iy, id;
  for (const auto& c : q.cols) iy.push_back(slot(c));
  for (const auto& c : dcols) id.push_back(slot(c));
  const io::ChannelData d = read_table_channels(file, names, q.t_col);  // time: t_col, else t_s, sec, ...
  const auto& v = d.data.values;
  const std::size_t n = d.data.rows();
  fd.y.assign(q.cols.size(), std::vector<double>(n));
  fd.t.resize(n);
  fd.T.resize(n);
  fd.det.assign(n, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    fd.t[i] = ns_to_seconds(d.data.t_ns[i]);
    fd.T[i] = to_K(q, ts, v[iT][i]);
    for (std::size_t c = 0; c < q.cols.size(); ++c) fd.y[c][i] = v[iy[c]][i] * q.output_scale;
    for (std::size_t k = 0; k < id.size(); ++k) fd.det[i](static_cast<Eigen::Index>(k)) = v[id[k]][i];
  }
  return fd;
}

// The static intervals of one file (cut into segment_s pieces) as thermal points, per column.
void add_points(const ThermalRequest& q, const FileData& fd, const calib::StaticDetectOptions& o,
                std::vector<ThermalPooledColumn>& pc, ThermalJobResult& out) {
  const auto& t = fd.t;
  const calib::StaticDetection sd = calib::detect_static_intervals(t, fd.det, o);
  if (sd.intervals.empty()) out.files_without_static_interval.push_back(fd.file);
  std::vector<calib::SampleInterval> pieces;
  for (const auto& iv : sd.intervals) {
    // Long still intervals become several points: the temperature drifts within them.
    const double len = t[iv.end - 1] - t[iv.begin];
    const auto nseg = q.segment_s > 0.0 ? std::max<std::size_t>(1, static_cast<std::size_t>(len / q.segment_s)) : 1;
    for (std::size_t g = 0; g < nseg; ++g) pieces.push_back({iv.begin + g * iv.size() / nseg, iv.begin + (g + 1) * iv.size() / nseg});
  }
  for (const auto& iv : pieces) {
    double Tm = 0.0;
    for (std::size_t i = iv.begin; i < iv.end; ++i) Tm += fd.T[i];
    Tm /= static_cast<double>(iv.size());
    for (std::size_t c = 0; c < q.cols.size(); ++c) {
      std::vector<Eigen::Vector3d> v;
      v.reserve(iv.size());
      for (std::size_t i = iv.begin; i < iv.end; ++i) v.emplace_back(fd.y[c][i], 0.0, 0.0);
      Eigen::Vector3d m, s, e;
      calib::interval_stats(v, {0, v.size()}, 10, m, s, e);
      pc[c].points.push_back({fd.file, t[iv.begin], t[iv.end - 1], iv.size(), Tm, m(0), e(0)});
    }
  }
  if (q.progress)
    q.progress(fmt::format("calib thermal: {} static interval(s) ({} points) in {}", sd.intervals.size(), pieces.size(), fd.file), 0, 0);
}

io::PlotSpec pooled_panel(const ThermalRequest& q, const ThermalPooledColumn& col) {
  const auto& f = col.fit;
  io::PlotSeries pts{"static-interval means (+-2 SE)", {}, {}, "yerrorbars", {}, {}, "pt 7 ps 0.8"};
  for (const auto& p : col.points) {
    pts.x.push_back(units::K_to_degC(p.T_K));
    pts.y.push_back(p.y);
    pts.ylo.push_back(p.y - 2.0 * p.y_sem);
    pts.yhi.push_back(p.y + 2.0 * p.y_sem);
  }
  const std::string sub =
      f.determined ? fmt::format("{} points from {} files; RMS of the means {:.3g} before, {:.3g} after", f.points, q.files.size(),
                                 f.rms_before, f.rms_after)
                   : fmt::format("{} points from {} files; span below the {} K needed; slope SE would be {:.2g} per K", f.points,
                                 q.files.size(), q.min_span_K, f.coeff_se.size() > 1 ? f.coeff_se(1) : std::nan(""));
  io::PlotSpec sp{io::plot_text(fmt::format("{} vs temperature: span {:.2f} K, {}", col.name, f.span_K,
                                            f.determined ? "fitted" : "coefficient NOT determined")),
                  io::plot_text(sub), "temperature (degC)", col.name, false, false, false, "top left", {pts}};
  if (f.determined) {
    io::PlotSeries fit{fmt::format("order-{} fit", f.order), {}, {}, "lines", {}, {}, "lw 2 lc rgb '#cc0000'"};
    for (int i = 0; i <= 100; ++i) {
      const double Tk = f.T_min_K + (f.T_max_K - f.T_min_K) * i / 100.0;
      fit.x.push_back(units::K_to_degC(Tk));
      fit.y.push_back(f.bias_at(Tk));
    }
    sp.series.push_back(fit);
  }
  return sp;
}

void pooled(const ThermalRequest& q, const TempSensor& ts, ThermalJobResult& out) {
  auto dcols = q.detect_cols.empty() ? q.cols : q.detect_cols;
  if (q.cols.empty()) throw RequestError("cols", "give at least one output column");
  if (dcols.size() > 3) throw RequestError("detect_cols", "give 1-3 columns for static detection");
  std::vector<ThermalPooledColumn> pc(q.cols.size());
  for (std::size_t c = 0; c < q.cols.size(); ++c) pc[c].name = q.cols[c];
  std::vector<FileData> fds;
  for (const auto& file : q.files) fds.push_back(read_pooled(q, ts, file, dcols));
  calib::StaticDetectOptions o;
  o.reference = calib::StaticDetectOptions::Reference::quietest;
  o.threshold_multiplier = q.threshold_multiplier;
  o.window_s = q.window_s;
  o.min_duration_s = q.min_static_s;
  o.trim_s = q.trim_s;
  o.quiet_percentile = q.quiet_percentile;
  // One sensor, one noise level: the threshold comes from the quietest file, so that a file that is
  // hand-held throughout does not get a threshold of its own that calls its calmest moments static.
  double ref = std::numeric_limits<double>::infinity();
  for (const auto& fd : fds) {
    o.source_name = fd.file;
    ref = std::min(ref, calib::detect_static_intervals(fd.t, fd.det, o).init_measure);
  }
  o.reference_measure = ref;
  for (const auto& fd : fds) {
    o.source_name = fd.file;
    add_points(q, fd, o, pc, out);
  }
  std::vector<io::PlotSpec> panels;
  for (auto& col : pc) {
    if (col.points.empty()) throw InputError(q.files.front(), 0, "", "no static interval found in any file");
    col.fit = calib::fit_thermal_points(col.points, q.order, q.min_span_K, q.files.front());
    out.all_determined = out.all_determined && col.fit.determined;
    if (!q.plot_dir.empty()) panels.push_back(pooled_panel(q, col));
  }
  out.columns = std::move(pc);
  if (!panels.empty()) {
    fs::create_directories(q.plot_dir);
    const auto fp = fs::path(q.plot_dir) / "thermal_pooled.png";
    io::write_plot_grid(fp, panels, static_cast<int>(panels.size()), 1, 1100, 380 * static_cast<int>(panels.size()) + 80);
    out.figures.push_back(fp.string());
  }
}

std::string plot_sweep(const ThermalRequest& q, const calib::ThermalFit& f, const std::vector<double>& T,
                       const std::vector<double>& u, const std::vector<double>& y) {
  fs::create_directories(q.plot_dir);
  const std::string& file = q.files.front();
  const std::string& col = q.cols.front();
  io::PlotSeries pts{"output (static samples)", {}, {}, "points", {}, {}, "pt 7 ps 0.3"};
  io::PlotSeries fit{"fitted bias b(T)", {}, {}, "lines", {}, {}, "lw 2 lc rgb '#cc0000'"};
  io::PlotSeries rb{"before (constant model)", {}, {}, "points", {}, {}, "pt 7 ps 0.3"};
  io::PlotSeries ra{"after (polynomial)", {}, {}, "points", {}, {}, "pt 7 ps 0.3 lc rgb '#cc0000'"};
  const std::size_t step = std::max<std::size_t>(1, T.size() / 4000);
  // "Before" is the order-0 reference: bias and SF at the centre temperature.
  for (std::size_t i = 0; i < T.size(); i += step) {
    const double sfT = f.sf_coeffs.size() ? f.sf_at(T[i]) : 0.0;
    if (u[i] == 0.0) {
      pts.x.push_back(units::K_to_degC(T[i]));
      pts.y.push_back(y[i]);
    }
    rb.x.push_back(units::K_to_degC(T[i]));
    rb.y.push_back(y[i] - f.bias_at(f.T_ref_K) - (f.sf_coeffs.size() ? f.sf_at(f.T_ref_K) * u[i] : 0.0));
    ra.x.push_back(units::K_to_degC(T[i]));
    ra.y.push_back(y[i] - f.bias_at(T[i]) - sfT * u[i]);
  }
  for (int i = 0; i <= 100; ++i) {
    const double Tk = f.T_min_K + (f.T_max_K - f.T_min_K) * i / 100.0;
    fit.x.push_back(units::K_to_degC(Tk));
    fit.y.push_back(f.bias_at(Tk));
  }
  io::PlotSpec p1{fmt::format("Bias vs temperature (order {})", f.bias_order), io::plot_text(file), "temperature (degC)",
                  "output (" + col + ")", false, false, false, "top left", {pts, fit}};
  io::PlotSpec p2{fmt::format("Residual: RMS before {:.3g}, after {:.3g}", f.rms_before, f.rms_after), io::plot_text(file),
                  "temperature (degC)", "residual (" + col + ")", false, false, false, "top left", {rb, ra}};
  const auto fp = fs::path(q.plot_dir) / "thermal.png";
  io::write_plot_grid(fp, {p1, p2}, 2, 1, 1100, 900);
  return fp.string();
}

void sweep(const ThermalRequest& q, const TempSensor& ts, ThermalJobResult& out) {
  if (q.cols.size() != 1) throw RequestError("cols", "a temperature-swept recording takes one output column");
  const std::string& file = q.files.front();
  std::vector<std::string> names{q.cols.front(), q.temp_col};
  if (!q.input_col.empty()) names.push_back(q.input_col);
  // The sweep fits every sample against temperature: sample times are not used (rows at 1 Hz).
  const io::ChannelData d = read_table_channels(file, names, "none", 1.0);
  const auto& v = d.data.values;
  std::vector<double> T, u, y;
  const std::size_t step = std::max<std::size_t>(q.decimate, 1);
  for (std::size_t i = 0; i < d.data.rows(); i += step) {
    T.push_back(to_K(q, ts, v[1][i]));
    y.push_back(v[0][i] * q.output_scale);
    double in = names.size() > 2 ? v[2][i] : 0.0;
    if (q.input_unit == "dps") in = units::deg_to_rad(in);
    u.push_back(in);
  }
  calib::ThermalOptions o;
  o.bias_order = q.order;
  o.sf_order = q.sf_order;
  o.min_span_K = q.min_span_K;
  o.source_name = file;
  out.sweep = ThermalSweepResult{calib::fit_thermal(T, u, y, o), T.size()};
  if (!q.plot_dir.empty()) out.figures.push_back(plot_sweep(q, out.sweep->fit, T, u, y));
}

}  // namespace

ThermalJobResult calib_thermal(const ThermalRequest& q) {
  if (q.files.empty()) throw RequestError("files", "give at least one recording");
  TempSensor ts;
  if (q.temp_unit == "V" || q.temp_unit == "counts") {
    const auto prof = io::load_profile(q.profile);
    if (!prof.temperature_sensor)
      throw InputError(q.profile, 0, "temperature_sensor", "profile has no temperature sensor: give the temperature in degC or K");
    ts = *prof.temperature_sensor;
  } else if (q.temp_unit != "degC" && q.temp_unit != "K") {
    throw RequestError("temp_unit", "must be V, counts, degC or K");
  }
  ThermalJobResult out;
  if (q.pooled || q.files.size() > 1) {
    if (!q.input_col.empty()) throw RequestError("input_col", "pooled static intervals fit the bias only (no applied input)");
    pooled(q, ts, out);
  } else {
    sweep(q, ts, out);
  }
  return out;
}

}  // namespace memsnav::app
