// `memsnav allan` file side: channel units, JSON, fit table, imu.yaml, figure (the run is app::allan).
#include "memsnav/io/allan_io.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/core/sample.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/plot.hpp"

namespace memsnav::io {

using allan::Kind;
using allan::StreamingAllan;
using allan::TauPoint;

std::optional<AllanUnit> allan_unit(const std::string& column, const std::string& ov) {
  // The one unit parser (core/sample.hpp); this only adds the Allan tables' view of it.
  const std::optional<Unit> u = ov.empty() ? unit_from_channel_name(column) : unit_from_string(ov);
  if (!u) {
    if (!ov.empty()) return std::nullopt;
    return AllanUnit{};
  }
  const UnitInfo info = unit_info(*u);
  AllanUnit a;
  a.label = info.unit == Unit::unitless ? "units" : std::string(info.label);
  if (info.physical && info.quantity == Quantity::angular_rate) a.quantity = "gyro";
  if (info.physical && info.quantity == Quantity::acceleration) a.quantity = "accel";
  a.to_si = a.quantity == "other" ? 0.0 : info.si_factor;
  return a;
}

// ---------------------------------------------------------------------------------------------------
namespace {

struct Human {
  double value = 0.0;
  std::string unit;
  double si = 0.0;
  std::string si_unit;
};

// term: 'Q', 'N', 'B', 'K'; v in channel units.
Human humanize(char term, double v, const AllanUnit& u) {
  Human h;
  const double si = u.to_si > 0.0 ? v * u.to_si : 0.0;
  const bool gyro = u.quantity == "gyro", acc = u.quantity == "accel";
  switch (term) {
    case 'Q':
      h.si_unit = gyro ? "rad" : acc ? "m/s" : u.label + "*s";
      h.si = si;
      if (gyro) { h.value = units::rad_to_deg(si); h.unit = "deg"; }
      if (acc) { h.value = si; h.unit = "m/s"; }
      break;
    case 'N':
      h.si_unit = gyro ? "rad/s/sqrt(Hz)" : acc ? "m/s^2/sqrt(Hz)" : u.label + "*sqrt(s)";
      h.si = si;
      if (gyro) { h.value = units::rad_per_sqrt_s_to_deg_per_sqrt_h(si); h.unit = "deg/sqrt(h)"; }
      if (acc) { h.value = units::mps_per_sqrt_s_to_mps_per_sqrt_h(si); h.unit = "m/s/sqrt(h)"; }
      break;
    case 'B':
      h.si_unit = gyro ? "rad/s" : acc ? "m/s^2" : u.label;
      h.si = si;
      if (gyro) { h.value = units::radps_to_deg_per_h(si); h.unit = "deg/h"; }
      if (acc) { h.value = units::mps2_to_mg(si); h.unit = "mg"; }
      break;
    case 'K':
      h.si_unit = gyro ? "rad/s^2/sqrt(Hz)" : acc ? "m/s^3/sqrt(Hz)" : u.label + "/sqrt(s)";
      h.si = si;
      if (gyro) { h.value = units::radps_to_deg_per_h(si) * 60.0; h.unit = "deg/h/sqrt(h)"; }
      if (acc) { h.value = units::mps2_to_mg(si) * 60.0; h.unit = "mg/sqrt(h)"; }
      break;
    default: break;
  }
  if (h.unit.empty()) { h.value = v; h.unit = h.si_unit; }
  return h;
}

std::string term_unit(char term, const AllanUnit& u) {
  switch (term) {
    case 'Q': return u.label + "*s";
    case 'N': return u.label + "*sqrt(s)";
    case 'B': return u.label;
    case 'K': return u.label + "/sqrt(s)";
    default: return u.label;
  }
}

nlohmann::json term_json(char term, const allan::NoiseTerm& t, double sum_value, double sum_sd, const AllanUnit& u) {
  nlohmann::json j;
  j["unit"] = term_unit(term, u);
  if (t.valid) {
    const Human h = humanize(term, t.value, u);
    j["line"] = {{"value", t.value}, {"read_at_tau_s", t.tau_s}, {"tau_range_s", {t.tau_lo_s, t.tau_hi_s}},
                 {"points", t.points}, {"human", h.value}, {"human_unit", h.unit}, {"si", h.si}, {"si_unit", h.si_unit}};
  } else {
    j["line"] = nullptr;
  }
  const Human hs = humanize(term, sum_value, u);
  const Human hd = humanize(term, sum_sd, u);  // the conversions are linear: the 1-sigma converts alike
  j["sum_fit"] = {{"value", sum_value}, {"human", hs.value}, {"human_unit", hs.unit}, {"si", hs.si},
                  {"si_unit", hs.si_unit}};
  // 1-sigma only where the full-covariance fit computed one (null: diagonal fallback, e.g. gapped records)
  if (sum_sd > 0.0) {
    j["sum_fit"]["sd"] = sum_sd;
    j["sum_fit"]["human_sd"] = hd.value;
    j["sum_fit"]["si_sd"] = hd.si;
  } else {
    j["sum_fit"]["sd"] = nullptr;
    j["sum_fit"]["human_sd"] = nullptr;
    j["sum_fit"]["si_sd"] = nullptr;
  }
  return j;
}

}  // namespace

std::string allan_json(const AllanRun& run, const AllanChannelResult& ch) {
  nlohmann::json j;
  j["channel"] = ch.name;
  j["unit"] = run.kind == Kind::tdev ? ch.unit.label + "*s" : ch.unit.label;
  j["kind"] = std::string(allan::kind_name(run.kind));
  j["integrated"] = run.integrated;
  j["file"] = run.file;
  j["rate_hz"] = run.rate_hz;
  j["rate_source"] = run.rate_source;
  j["n"] = ch.n;
  j["clipped_samples"] = ch.clipped;
  std::vector<double> tau, dev, lo, hi, edf;
  std::vector<std::size_t> nt;
  std::vector<int> alpha;
  std::vector<bool> exact;
  for (const auto& p : ch.points) {
    tau.push_back(p.tau_s); dev.push_back(p.dev); lo.push_back(p.lo); hi.push_back(p.hi);
    nt.push_back(p.n_terms); alpha.push_back(p.alpha); edf.push_back(p.edf); exact.push_back(p.exact);
  }
  j["tau_s"] = tau;
  j["adev"] = dev;
  j["adev_lo"] = lo;
  j["adev_hi"] = hi;
  j["n_terms"] = nt;
  j["alpha"] = alpha;
  j["edf"] = edf;
  j["exact"] = exact;
  nlohmann::json fit;
  fit["Q"] = term_json('Q', ch.fit.q, ch.fit.sum_q, ch.fit.sum_q_sd, ch.unit);
  fit["N"] = term_json('N', ch.fit.n, ch.fit.sum_n, ch.fit.sum_n_sd, ch.unit);
  fit["B"] = term_json('B', ch.fit.b, ch.fit.sum_b, ch.fit.sum_b_sd, ch.unit);
  fit["K"] = term_json('K', ch.fit.k, ch.fit.sum_k, ch.fit.sum_k_sd, ch.unit);
  fit["sum_fit_tau_range_s"] = {ch.fit.sum_tau_lo_s, ch.fit.sum_tau_hi_s};
  fit["sum_fit_covariance"] = ch.fit.sum_correlated ? "full (OADEV GLS)" : "diagonal";
  fit["sum_fit_model_error"] = ch.fit.sum_model_error;
  fit["sum_fit_chi2"] = ch.fit.sum_chi2;
  j["fit"] = fit;
  nlohmann::json gaps = nlohmann::json::array();
  for (const auto& g : run.gaps) gaps.push_back({{"t_s", g.t_s}, {"dt_s", g.dt_s}, {"line", g.line}});
  j["gaps"] = gaps;
  j["segments"] = run.segments;
  j["skipped_tau_s"] = ch.skipped_tau_s;
  j["notes"] = run.notes;
  return j.dump();
}

std::string allan_fit_table(const AllanChannelResult& ch) {
  std::ostringstream o;
  const auto& f = ch.fit;
  o << fmt::format("noise terms of {} ({}):\n", ch.name, ch.unit.label);
  const auto line = [&](char term, const char* what, const allan::NoiseTerm& t, double sum, double sd) {
    const Human hs = humanize(term, sum, ch.unit);
    const Human hd = humanize(term, sd, ch.unit);
    o << fmt::format("  {} {:<24}", term, what);
    if (t.valid) {
      const Human h = humanize(term, t.value, ch.unit);
      o << fmt::format(" line: {:.4g} {} ({:.4g} {})", h.value, h.unit, h.si, h.si_unit);
      if (term == 'B') o << fmt::format(" at tau {:.4g} s", t.tau_s);
      else o << fmt::format(" from tau {:.3g}..{:.3g} s", t.tau_lo_s, t.tau_hi_s);
    } else {
      o << " line: (no region with this slope)";
    }
    if (sd > 0.0) o << fmt::format(" | sum fit: {:.4g} ± {:.2g} {} (1 sigma)\n", hs.value, hd.value, hs.unit);
    else o << fmt::format(" | sum fit: {:.4g} {}\n", hs.value, hs.unit);
  };
  line('Q', "quantisation (-1)", f.q, f.sum_q, f.sum_q_sd);
  line('N', "random walk (-1/2)", f.n, f.sum_n, f.sum_n_sd);
  line('B', "bias instability (0)", f.b, f.sum_b, f.sum_b_sd);
  line('K', "rate random walk (+1/2)", f.k, f.sum_k, f.sum_k_sd);
  o << fmt::format("  sum fit: {} covariance, model error {:.3g} % added per point, chi2 {:.4g} over {} points\n",
                   f.sum_correlated ? "full OADEV" : "diagonal", 100.0 * f.sum_model_error, f.sum_chi2, f.sum_points);
  return o.str();
}

namespace {

// One Kalibr value with where it came from: the sum fit (with its 1 sigma when the correlated fit gave
// one) when the fit used the term, else the line reading, else nothing. `supported` is false when the
// value rests on the sum fit alone and the line reading found no region with the term's slope, or the
// 1 sigma is as large as half the value: written, but flagged.
struct YamlTerm {
  double value = 0.0;  // SI
  double sd = 0.0;     // SI, 0 = not available
  std::string source;  // "sum fit", "-1/2 line at tau = 1 s", "not visible"
  bool supported = true;
};

YamlTerm yaml_term(double sum, double sum_sd, const allan::NoiseTerm& line, double to_si, const char* line_name) {
  YamlTerm t;
  if (sum > 0.0) {
    t.value = sum * to_si;
    t.sd = sum_sd * to_si;
    t.source = "sum fit";
    t.supported = line.valid && !(sum_sd > 0.5 * sum);
  } else if (line.valid) {
    t.value = line.value * to_si;
    t.source = fmt::format("{} line at tau = {:.3g} s", line_name, line.tau_s);
  } else {
    t.source = "not visible in the data";
  }
  return t;
}

std::string yaml_label(const std::string& channel, const YamlTerm& t) {
  std::string s = channel.empty() ? t.source : channel + ", " + t.source;
  if (t.sd > 0.0) s += fmt::format(", 1 sigma {:.2e}", t.sd);
  if (!t.supported) s += "; FLAG: weakly supported (no region with this slope, or 1 sigma > value/2)";
  return s;
}

}  // namespace

void write_imu_yaml(const std::filesystem::path& out, const AllanRun& run) {
  // Kalibr wants one number per sensor type: the largest axis (conservative). Every number is labelled
  // with the axis and the estimate it came from, and flagged when the data barely supports it.
  struct Pick {
    YamlTerm n, k;
    std::string n_from, k_from;
    bool have = false;
  } gyro, acc;
  std::ostringstream axes;
  for (const auto& ch : run.channels) {
    if (ch.unit.to_si <= 0.0) continue;
    const YamlTerm n = yaml_term(ch.fit.sum_n, ch.fit.sum_n_sd, ch.fit.n, ch.unit.to_si, "-1/2");
    const YamlTerm k = yaml_term(ch.fit.sum_k, ch.fit.sum_k_sd, ch.fit.k, ch.unit.to_si, "+1/2");
    axes << fmt::format("#   {}: noise_density {:.6e} ({}), random_walk {:.6e} ({})\n", ch.name, n.value,
                        yaml_label("", n), k.value, yaml_label("", k));
    Pick* p = ch.unit.quantity == "gyro" ? &gyro : ch.unit.quantity == "accel" ? &acc : nullptr;
    if (!p) continue;
    p->have = true;
    if (n.value >= p->n.value) { p->n = n; p->n_from = ch.name; }
    if (k.value >= p->k.value) { p->k = k; p->k_from = ch.name; }
  }
  if (!gyro.have && !acc.have)
    throw InputError(run.file, 0, "", "imu.yaml needs a gyro (_dps/_radps) or accelerometer (_g/_mg/_mps2) channel, or a unit given for the channel");
  const auto value = [](const char* key, const YamlTerm& t, const std::string& from, bool have, const char* unit) {
    if (!have) return fmt::format("{}: {:.6e}   # {}; no such channel\n", key, 0.0, unit);
    return fmt::format("{}: {:.6e}   # {}; {}\n", key, t.value, unit, yaml_label(from, t));
  };
  std::ostringstream y;
  y << "# Kalibr IMU noise model, written by memsnav allan from " << run.file << "\n"
    << "# Allan " << allan::kind_name(run.kind) << "; largest axis per sensor. Each value: the sum fit's coefficient"
    << " (1 sigma when the correlated fit gave one) when the fit used the term, else the line reading (N: -1/2 line"
    << " at tau = 1 s, K: +1/2 line at tau = 3 s), else 0 (not visible). FLAG: written but weakly supported.\n"
    << axes.str();
  y << "#Accelerometers\n"
    << value("accelerometer_noise_density", acc.n, acc.n_from, acc.have, "m/s^2/sqrt(Hz)")
    << value("accelerometer_random_walk", acc.k, acc.k_from, acc.have, "m/s^3/sqrt(Hz)");
  y << "#Gyroscopes\n"
    << value("gyroscope_noise_density", gyro.n, gyro.n_from, gyro.have, "rad/s/sqrt(Hz)")
    << value("gyroscope_random_walk", gyro.k, gyro.k_from, gyro.have, "rad/s^2/sqrt(Hz)");
  y << "rostopic: /imu0\n" << fmt::format("update_rate: {:.6g}   # Hz\n", run.rate_hz);
  write_file_atomic(out, y.str());
}

void write_allan_plot(const std::filesystem::path& out, const AllanRun& run) {
  std::vector<PlotSpec> panels;
  for (const auto& ch : run.channels) {
    PlotSpec s;
    // titles are gnuplot "enhanced" text: escape '_' so column names do not turn into subscripts
    const auto esc = [](std::string t) {
      std::string o;
      for (char c : t) {
        if (c == '_' || c == '^') o += '\\';
        o += c;
      }
      return o;
    };
    s.title = esc(fmt::format("Allan deviation ({}) of {}", allan::kind_name(run.kind), ch.name));
    s.subtitle = esc(fmt::format("{} | N = {} samples | {:.6g} Hz | {}{}", std::filesystem::path(run.file).filename().string(),
                                 ch.n, run.rate_hz, run.integrated ? "integrated input" : "rate input",
                                 run.gaps.empty() ? "" : fmt::format(" | {} gaps", run.gaps.size())));
    s.xlabel = "averaging time tau (s)";
    s.ylabel = fmt::format("{} ({})", allan::kind_name(run.kind), run.kind == Kind::tdev ? ch.unit.label + "*s" : ch.unit.label);
    s.logx = s.logy = true;
    s.key = "top right font ',9'";
    if (ch.points.empty()) { panels.push_back(s); continue; }
    PlotSeries e;
    e.title = "estimate, 68 % interval";
    e.style = "yerrorbars";
    e.extra = "pt 7 ps 0.6 lc rgb '#1f4e9a'";
    PlotSeries l;
    l.title = "";
    l.style = "lines";
    l.extra = "lc rgb '#1f4e9a' lw 1";
    const bool dense = ch.points.size() > 200;
    for (const auto& p : ch.points) {
      l.x.push_back(p.tau_s);
      l.y.push_back(p.dev);
    }
    // error bars thinned for every-tau runs so the figure stays readable
    const std::size_t step = dense ? ch.points.size() / 60 : 1;
    for (std::size_t i = 0; i < ch.points.size(); i += std::max<std::size_t>(step, 1)) {
      const auto& p = ch.points[i];
      e.x.push_back(p.tau_s); e.y.push_back(p.dev);
      e.ylo.push_back(p.lo > 0 ? p.lo : p.dev); e.yhi.push_back(p.hi > 0 ? p.hi : p.dev);
    }
    const double t0 = ch.points.front().tau_s, t1 = ch.points.back().tau_s;
    // Each fitted line is drawn over the tau range it was fitted on, extended 4x each way.
    const auto line_series = [&](const std::string& title, double slope, double value_at, double read_tau,
                                 const std::string& color, double lo, double hi) {
      PlotSeries ls;
      ls.title = title;
      ls.extra = "lw 2 dt 2 lc rgb '" + color + "'";
      const double a = std::max(t0, lo / 4.0), b = std::min(t1, hi * 4.0);
      for (int i = 0; i <= 40; ++i) {
        const double t = a * std::pow(b / a, i / 40.0);
        ls.x.push_back(t);
        ls.y.push_back(value_at * std::pow(t / read_tau, slope));
      }
      return ls;
    };
    const auto& f = ch.fit;
    if (f.q.valid) {
      const Human h = humanize('Q', f.q.value, ch.unit);
      s.series.push_back(line_series(fmt::format("Q = {:.3g} {} (slope -1)", h.value, h.unit), -1.0,
                                     std::sqrt(3.0) * f.q.value, 1.0, "#8c564b", f.q.tau_lo_s, f.q.tau_hi_s));
    }
    if (f.n.valid) {
      const Human h = humanize('N', f.n.value, ch.unit);
      s.series.push_back(line_series(fmt::format("N = {:.3g} {} (slope -1/2, read at 1 s)", h.value, h.unit), -0.5,
                                     f.n.value, 1.0, "#d62728", f.n.tau_lo_s, f.n.tau_hi_s));
    }
    if (f.b.valid) {
      const Human h = humanize('B', f.b.value, ch.unit);
      s.series.push_back(line_series(fmt::format("B = {:.3g} {} (flat, at tau = {:.3g} s)", h.value, h.unit, f.b.tau_s),
                                     0.0, 0.664 * f.b.value, 1.0, "#2ca02c", f.b.tau_s / 2.5, f.b.tau_s * 2.5));
    }
    if (f.k.valid) {
      const Human h = humanize('K', f.k.value, ch.unit);
      s.series.push_back(line_series(fmt::format("K = {:.3g} {} (slope +1/2, read at 3 s)", h.value, h.unit), 0.5,
                                     f.k.value, 3.0, "#9467bd", f.k.tau_lo_s, f.k.tau_hi_s));
    }
    if (f.sum_points > 0) {
      PlotSeries m;
      const Human hn = humanize('N', f.sum_n, ch.unit), hb = humanize('B', f.sum_b, ch.unit),
                  hk = humanize('K', f.sum_k, ch.unit);
      m.title = fmt::format("sum fit: N = {:.3g} {}, B = {:.3g} {}, K = {:.3g} {}", hn.value, hn.unit, hb.value,
                            hb.unit, hk.value, hk.unit);
      m.extra = "lw 1.5 lc rgb '#ff7f0e'";
      for (int i = 0; i <= 80; ++i) {
        const double t = t0 * std::pow(t1 / t0, i / 80.0);
        m.x.push_back(t);
        m.y.push_back(allan::noise_model(f, t));
      }
      s.series.push_back(m);
    }
    s.series.insert(s.series.begin(), e);
    s.series.insert(s.series.begin() + 1, l);
    panels.push_back(s);
  }
  if (panels.size() == 1) {
    write_plot(out, panels.front(), 1100, 750);
  } else {
    const int cols = panels.size() > 3 ? 3 : static_cast<int>(panels.size());
    const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
    write_plot_grid(out, panels, rows, cols, 820 * cols, 620 * rows);
  }
}

}  // namespace memsnav::io
