#include "navigate_plot.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/io/plot.hpp"

namespace memsnav::app::detail {

namespace {

// gnuplot's enhanced text: '_' and '^' would start sub/superscripts.
std::string escaped(const std::string& t) {
  std::string o;
  for (const char c : t) {
    if (c == '_' || c == '^' || c == '@' || c == '&') o += '\\';
    o += c;
  }
  return o;
}

double seconds(std::int64_t t_ns, std::int64_t t0_ns) { return static_cast<double>(t_ns - t0_ns) * 1e-9; }

// Seen from above with x (initial forward) up the page and y (initial right) to the right, so the
// figure is not mirrored: horizontal axis y, vertical axis x.
io::PlotSpec path_panel(const NavigateResult& r, const NavTrack& tr, const std::string& ref_name,
                        const std::vector<Eigen::Vector3d>& ref) {
  io::PlotSpec p;
  p.title = "Path from above (" + r.method + ")";
  p.subtitle = escaped(r.source);
  p.xlabel = "y, initial right (m)";
  p.ylabel = "x, initial forward (m)";
  p.equal_axes = true;
  p.key = "outside bottom center horizontal";
  io::PlotSeries path{"estimate", {}, {}, "lines", {}, {}, "lw 1.5 lc rgb '#1f77b4'"};
  io::PlotSeries stance{"stance points", {}, {}, "points", {}, {}, "pt 7 ps 0.6 lc rgb '#d62728'"};
  for (std::size_t i = 0; i < tr.size(); ++i) {
    path.x.push_back(tr.p_nb_n[i].y());
    path.y.push_back(tr.p_nb_n[i].x());
    // One point per stance: its first sample.
    if (tr.still[i] && (i == 0 || !tr.still[i - 1])) {
      stance.x.push_back(tr.p_nb_n[i].y());
      stance.y.push_back(tr.p_nb_n[i].x());
    }
  }
  if (!ref.empty()) {
    io::PlotSeries rs{"reference (" + ref_name + ", aligned)", {}, {}, "lines", {}, {}, "lw 1 dt 2 lc rgb '#2ca02c'"};
    for (const auto& q : ref) {
      rs.x.push_back(q.y());
      rs.y.push_back(q.x());
    }
    p.series.push_back(std::move(rs));
  }
  p.series.push_back(std::move(path));
  if (!stance.x.empty()) p.series.push_back(std::move(stance));
  io::PlotSeries start{"start", {tr.p_nb_n.front().y()},       {tr.p_nb_n.front().x()}, "points", {},
                       {},      "pt 5 ps 1.5 lc rgb '#000000'"};
  p.series.push_back(std::move(start));
  return p;
}

io::PlotSpec height_panel(const NavTrack& tr, const std::vector<std::int64_t>& ref_t,
                          const std::vector<Eigen::Vector3d>& ref) {
  io::PlotSpec p;
  p.title = "Height against time";
  p.xlabel = "time since start (s)";
  p.ylabel = "height, up (m)";
  io::PlotSeries h{"estimate", {}, {}, "lines", {}, {}, "lc rgb '#1f77b4'"};
  for (std::size_t i = 0; i < tr.size(); ++i) {
    h.x.push_back(seconds(tr.t_ns[i], tr.t_ns.front()));
    h.y.push_back(-tr.p_nb_n[i].z());
  }
  p.series.push_back(std::move(h));
  if (!ref.empty()) {
    io::PlotSeries rs{"reference", {}, {}, "lines", {}, {}, "dt 2 lc rgb '#2ca02c'"};
    for (std::size_t i = 0; i < ref.size(); ++i) {
      rs.x.push_back(seconds(ref_t[i], tr.t_ns.front()));
      rs.y.push_back(-ref[i].z());
    }
    p.series.push_back(std::move(rs));
  }
  return p;
}

// The detector's statistic and threshold (log scale) when the navigator has a detector, else the
// still flag (0/1).
io::PlotSpec detector_panel(const NavTrack& tr) {
  io::PlotSpec p;
  p.xlabel = "time since start (s)";
  if (!tr.detector_statistic.empty()) {
    p.title = "Stance detector";
    p.ylabel = "statistic (dimensionless)";
    p.logy = true;
    io::PlotSeries st{"statistic", {}, {}, "lines", {}, {}, "lc rgb '#9467bd'"};
    io::PlotSeries th{"threshold", {}, {}, "lines", {}, {}, "dt 2 lc rgb '#000000'"};
    // Log scale: a noise-free stance drives the statistic towards 0; draw it at 1e-4 of the lowest
    // threshold so the figure keeps the decades that matter.
    double floor = std::numeric_limits<double>::infinity();
    for (const double th_i : tr.detector_threshold)
      if (th_i > 0.0) floor = std::min(floor, 1e-4 * th_i);
    for (std::size_t i = 0; i < tr.size(); ++i) {
      const double t = seconds(tr.t_ns[i], tr.t_ns.front());
      const double v = tr.detector_statistic[i];
      if (v >= 0.0) {  // NaN (no output yet) left out
        st.x.push_back(t);
        st.y.push_back(std::isfinite(floor) ? std::max(v, floor) : v);
      }
      if (tr.detector_threshold[i] > 0.0) {
        th.x.push_back(t);
        th.y.push_back(tr.detector_threshold[i]);
      }
    }
    p.series.push_back(std::move(st));
    if (!th.x.empty()) p.series.push_back(std::move(th));
    return p;
  }
  p.title = "Still flag";
  p.ylabel = "still (1) / moving (0)";
  io::PlotSeries s{"still", {}, {}, "steps", {}, {}, "lc rgb '#d62728'"};
  for (std::size_t i = 0; i < tr.size(); ++i) {
    s.x.push_back(seconds(tr.t_ns[i], tr.t_ns.front()));
    s.y.push_back(tr.still[i] ? 1.0 : 0.0);
  }
  p.series.push_back(std::move(s));
  return p;
}

io::PlotSpec heading_panel(const NavTrack& tr) {
  io::PlotSpec p;
  p.title = "Heading against time";
  p.xlabel = "time since start (s)";
  p.ylabel = "heading, clockwise, unwrapped (deg)";
  io::PlotSeries h{"heading", {}, {}, "lines", {}, {}, "lc rgb '#ff7f0e'"};
  double prev = 0.0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    // Unwrapped, so a turn through +-180 deg is not drawn as a jump across the panel.
    double y = tr.yaw_deg[i];
    if (i > 0) y = prev + std::remainder(y - prev, 360.0);
    prev = y;
    h.x.push_back(seconds(tr.t_ns[i], tr.t_ns.front()));
    h.y.push_back(y);
  }
  p.series.push_back(std::move(h));
  return p;
}

}  // namespace

void write_navigate_plot(const std::filesystem::path& out, const NavigateResult& r, const NavTrack& tr,
                         const std::string& ref_name, const std::vector<std::int64_t>& ref_t,
                         const std::vector<Eigen::Vector3d>& ref) {
  if (tr.size() == 0) throw std::invalid_argument("write_navigate_plot: empty track");
  const std::vector<io::PlotSpec> panels{path_panel(r, tr, ref_name, ref), height_panel(tr, ref_t, ref),
                                         detector_panel(tr), heading_panel(tr)};
  try {
    io::write_plot_grid(out, panels, 2, 2, 1400, 1100);
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw InputError(out.string(), 0, "", std::string("cannot draw the figure: ") + e.what());
  }
}

}  // namespace memsnav::app::detail
