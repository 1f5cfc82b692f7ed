// The report's test plan (section 6) as Monte Carlo experiments over simulated units.
// Why this file is long: the six experiments share the simulation, accumulation, envelope and
// theory helpers at the top, and each experiment is one function of ~60-120 lines that reads like the
// report's table it reproduces; splitting them would scatter those shared helpers across files.
#include "memsnav/experiment/monte_carlo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "memsnav/core/units.hpp"
#include "memsnav/experiment/methods.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/sim/rng.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "memsnav/sim/trajectory.hpp"

namespace memsnav::experiment {

// ---------------------------------------------------------------------------------------------------
// Names.

Method method(Variant v) {
  switch (v) {
    case Variant::legacy: return {v, "legacy", "legacy"};
    case Variant::legacy_threshold: return {v, "legacy-threshold", "legacy"};
    case Variant::legacy_nothreshold: return {v, "legacy-nothreshold", "legacy"};
    case Variant::whole_bias: return {v, "whole-bias", "legacy"};
    case Variant::recal_50: return {v, "recal-50", "legacy"};
    case Variant::navigator: return {v, "planar", "planar"};
  }
  return {};
}

std::string method_description(const Method& m) {
  switch (m.variant) {
    case Variant::legacy:
      return "report 5.2 pipeline as the report ran each test (0.15 m/s^2 threshold in Tables 5, 7, 8; off in "
             "the initial test and 6.6), bias from 50 gyro then 50 accelerometer points";
    case Variant::legacy_threshold: return "legacy with the 0.15 m/s^2 threshold forced on in every case";
    case Variant::legacy_nothreshold: return "legacy with the threshold forced off in every case";
    case Variant::whole_bias:
      return "legacy, no threshold, bias = mean of the whole data record (oracle, report 6.6; stationary only)";
    case Variant::recal_50:
      return "legacy, no threshold, bias re-estimated from each 50-point data block (oracle for still data, 6.6)";
    case Variant::navigator:
      for (const auto& n : nav::navigators())
        if (n.name == m.navigator)
          return (m.name == m.navigator ? "" : "the " + m.navigator + " navigator: ") +
                 "50-point bias, no threshold; " + n.description;
      return "navigator " + m.navigator;
  }
  return "";
}

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v{"legacy", "legacy-threshold", "legacy-nothreshold", "whole-bias", "recal-50", "modern"};
    for (const auto& name : nav::navigator_names())
      if (std::find(v.begin(), v.end(), name) == v.end()) v.push_back(name);
    return v;
  }();
  return n;
}

std::optional<Method> parse_method(std::string_view name) {
  for (Variant v : {Variant::legacy, Variant::legacy_threshold, Variant::legacy_nothreshold, Variant::whole_bias,
                    Variant::recal_50})
    if (method(v).name == name) return method(v);
  // The planar strapdown was the experiments' "modern" method before it became a navigator.
  if (name == "modern") return Method{Variant::navigator, "modern", "planar"};
  for (const auto& n : nav::navigator_names())
    if (n == name) return Method{Variant::navigator, n, n};
  return std::nullopt;
}

const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> n{"stationary", "rotary", "track-1d", "planar-2d", "bias-analysis",
                                          "spec-tests"};
  return n;
}

// ---------------------------------------------------------------------------------------------------
// Statistics.

double percentile_sorted(const std::vector<double>& s, double p) {
  if (s.empty()) return 0.0;
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(s.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, s.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return s[lo] + f * (s[hi] - s[lo]);
}

Stat compute_stat(const std::vector<double>& v) {
  Stat st;
  st.n = v.size();
  if (v.empty()) return st;
  double sum = 0.0, sum_abs = 0.0;
  std::size_t zeros = 0;
  std::vector<double> a;
  a.reserve(v.size());
  st.min = v.front();
  st.max = v.front();
  for (double x : v) {
    sum += x;
    sum_abs += std::abs(x);
    a.push_back(std::abs(x));
    st.min = std::min(st.min, x);
    st.max = std::max(st.max, x);
    if (std::abs(x) < 1e-3) ++zeros;
  }
  const double n = static_cast<double>(v.size());
  st.mean = sum / n;
  st.mean_abs = sum_abs / n;
  double ss = 0.0;
  for (double x : v) ss += (x - st.mean) * (x - st.mean);
  st.std = v.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  std::sort(a.begin(), a.end());
  st.p50_abs = percentile_sorted(a, 50.0);
  st.p90_abs = percentile_sorted(a, 90.0);
  st.p95_abs = percentile_sorted(a, 95.0);
  st.max_abs = a.back();
  st.zero_fraction = static_cast<double>(zeros) / n;
  return st;
}

const Metric* Case::find(std::string_view key) const {
  for (const auto& m : metrics)
    if (m.key == key) return &m;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------------
// Theory of the modelled stationary error components.

ModelNoise model_noise(const sensor::TestBedConfig& tb, const sim::ErrorSwitches& sw, const sim::ErrorParams& p) {
  ModelNoise mn;
  const double dt = tb.sample_interval_s;
  const auto& acc = tb.accelerometer;
  const auto& gyr = tb.gyroscope;
  const double acc_sens = acc.sensitivity_V_per_si.nominal();
  const double gyr_sens = gyr.sensitivity_V_per_si.nominal();
  const double acc_bw = acc.bandwidth_hz(tb.accel_C_F);
  const double gyr_bw = gyr.bandwidth_hz(tb.gyro_C_F);
  const auto filtered = [&](double density, double bw) {
    theory::NoiseComponent c = theory::rc_filtered(density, bw, dt);
    if (!sw.output_filter) c.rho = 0.0;  // simulator: independent samples of the same variance
    return c;
  };
  if (sw.white_noise) {
    mn.accel_white.push_back(filtered(acc.noise_density_si_per_sqrt_hz, acc_bw));
    mn.gyro_white.push_back(filtered(gyr.noise_density_si_per_sqrt_hz, gyr_bw));
  }
  mn.accel_all = mn.accel_white;
  mn.gyro_all = mn.gyro_white;
  if (sw.bias_instability) {
    mn.accel_all.push_back(theory::gauss_markov(p.accel_bias_instability_V / acc_sens, p.bias_correlation_s, dt));
    mn.gyro_all.push_back(theory::gauss_markov(p.gyro_bias_instability_V / gyr_sens, p.bias_correlation_s, dt));
  }
  if (sw.noise_spikes) {
    // Spikes of magnitude uniform in [a, b], random sign, probability q per sample: white of variance
    // q * E[A^2] = q * (b^3 - a^3) / (3 (b - a)).
    const auto spike_var = [&](double a, double b) {
      return b > a ? p.spike_probability * (b * b * b - a * a * a) / (3.0 * (b - a)) : p.spike_probability * a * a;
    };
    mn.accel_all.push_back(theory::white(std::sqrt(spike_var(p.accel_spike_min_mps2, p.accel_spike_max_mps2))));
    mn.gyro_all.push_back(theory::white(std::sqrt(spike_var(p.gyro_spike_min_radps, p.gyro_spike_max_radps))));
  }
  if (sw.adc_quantisation) {
    // Quantisation is white only when the rest dithers the ADC; count it only then (sigma >= q/2).
    const auto fast_sigma = [](const std::vector<theory::NoiseComponent>& cs) {
      double v = 0.0;
      for (const auto& c : cs)
        if (c.rho < 0.9) v += c.sigma_si * c.sigma_si;
      return std::sqrt(v);
    };
    const double q_acc = tb.adc.volts_per_count() / acc_sens, q_gyr = tb.adc.volts_per_count() / gyr_sens;
    if (fast_sigma(mn.accel_all) >= 0.5 * q_acc) mn.accel_all.push_back(theory::white(theory::quantisation_sigma(q_acc)));
    if (fast_sigma(mn.gyro_all) >= 0.5 * q_gyr) mn.gyro_all.push_back(theory::white(theory::quantisation_sigma(q_gyr)));
  }
  return mn;
}

namespace {

using sim::Trajectory;

// ---------------------------------------------------------------------------------------------------
// Simulation of one run.

struct Sim {
  Recording rec;
  std::vector<double> tx, ty, th_deg;  // truth per frame (n frame, heading clockwise)
  std::vector<double> trate_dps;
};

Sim simulate(const sensor::TestBedConfig& tb, const std::shared_ptr<const Trajectory>& traj,
             const Options& opt, const sim::ErrorSwitches& sw, std::uint64_t run_seed, std::size_t frames) {
  sim::SimConfig sc;
  sc.switches = sw;
  sc.params = opt.params;
  sc.timing.mean_interval_s = tb.sample_interval_s;
  if (std::isfinite(tb.sample_interval_max_s)) sc.timing.gap_interval_s = tb.sample_interval_max_s;
  sc.seed = run_seed;
  sc.unit_index = 0;
  sc.max_frames = static_cast<std::int64_t>(frames);
  sim::TestBedSimulator s(tb, traj, sc);
  std::vector<Frame> fr(frames);
  std::vector<sim::TruthState> truth(frames);
  const std::size_t got = s.generate(frames, fr.data(), truth.data());
  if (got != frames) throw std::logic_error("experiment: trajectory too short for the requested frames");
  Sim out;
  out.rec.t_ns.resize(got);
  out.rec.acc_x_counts.resize(got);
  out.rec.acc_y_counts.resize(got);
  out.rec.gyro_counts.resize(got);
  out.rec.still.resize(got);
  out.tx.resize(got);
  out.ty.resize(got);
  out.th_deg.resize(got);
  out.trate_dps.resize(got);
  for (std::size_t i = 0; i < got; ++i) {
    out.rec.t_ns[i] = fr[i].t_ns;
    out.rec.acc_x_counts[i] = fr[i].value[0];
    out.rec.acc_y_counts[i] = fr[i].value[1];
    out.rec.gyro_counts[i] = fr[i].value[2];
    out.rec.still[i] = truth[i].still ? 1 : 0;
    out.tx[i] = truth[i].p_nb_n.x();
    out.ty[i] = truth[i].p_nb_n.y();
    out.th_deg[i] = units::rad_to_deg(truth[i].heading_rad);
    out.trate_dps[i] = units::rad_to_deg(truth[i].yaw_rate_radps);
  }
  return out;
}

// A still board held at a fixed roll/pitch (the +-1 g tilt tests of 6.7.3).
class TiltTrajectory final : public Trajectory {
 public:
  TiltTrajectory(double roll_rad, double pitch_rad, double duration_s)
      : roll_(roll_rad), pitch_(pitch_rad), duration_(duration_s) {}
  sim::TruthState at(double t_s) const override {
    sim::TruthState s;
    s.t_s = t_s;
    s.roll_rad = roll_;
    s.pitch_rad = pitch_;
    s.still = true;
    return s;
  }
  double duration_s() const override { return duration_; }
  std::string name() const override { return "tilt"; }

 private:
  double roll_, pitch_, duration_;
};

// ---------------------------------------------------------------------------------------------------
// Accumulating cases.

struct CaseAcc {
  Case c;
  std::vector<std::vector<double>> err_x, err_h;  // per run, per data step (for envelopes)
  double dt = 0.165;
  std::size_t points = 0;
  const sensor::TestBedConfig* tb = nullptr;
  bool want_theory = true;  // theory curves for the heading (and the position unless theory_x is false)
  bool theory_x = true;     // position theory applies (no threshold in the processing)

  Metric& metric(const std::string& key, const std::string& label, const std::string& unit) {
    for (auto& m : c.metrics)
      if (m.key == key) return m;
    c.metrics.push_back(Metric{key, label, unit, {}, {}});
    return c.metrics.back();
  }
  void add(const std::string& key, const std::string& label, const std::string& unit, double v) {
    metric(key, label, unit).values.push_back(v);
  }
};

std::size_t cal_points(const sensor::TestBedConfig& tb) {
  return tb.calibration_points > 0 ? static_cast<std::size_t>(tb.calibration_points) : 50;
}

void keep_trace(Result& res, const Options& opt, std::size_t run, const std::string& name, const Sim& s,
                const Track& tr, std::size_t d0, std::size_t& kept) {
  if (kept >= opt.trace_runs) return;
  ++kept;
  Trace t;
  t.run = run;
  t.case_name = name;
  const std::size_t n = tr.x_m.size();
  const double t0 = static_cast<double>(s.rec.t_ns[d0]) * 1e-9;
  for (std::size_t i = 0; i < n; ++i) {
    t.t_s.push_back(static_cast<double>(s.rec.t_ns[d0 + i]) * 1e-9 - t0);
    t.x_m.push_back(tr.x_m[i]);
    t.y_m.push_back(tr.y_m[i]);
    t.heading_deg.push_back(tr.heading_deg[i]);
    t.true_x_m.push_back(s.tx[d0 + i] - s.tx[d0]);
    t.true_y_m.push_back(s.ty[d0 + i] - s.ty[d0]);
    t.true_heading_deg.push_back(s.th_deg[d0 + i] - s.th_deg[d0]);
    t.acc_x_counts.push_back(s.rec.acc_x_counts[d0 + i]);
    t.acc_y_counts.push_back(s.rec.acc_y_counts[d0 + i]);
    t.gyro_counts.push_back(s.rec.gyro_counts[d0 + i]);
  }
  res.traces.push_back(std::move(t));
}

// Final errors of one processed run (estimate minus truth, data frame 0 as origin).
struct Final {
  double ex = 0, ey = 0, eh = 0;  // m, m, deg
  double x = 0, y = 0, h = 0;     // estimate
  double dx = 0, dy = 0, dh = 0;  // truth change
};
Final final_of(const Sim& s, const Track& tr, std::size_t d0) {
  Final f;
  const std::size_t last = s.rec.size() - 1;
  f.x = tr.x_m.back();
  f.y = tr.y_m.back();
  f.h = tr.heading_deg.back();
  f.dx = s.tx[last] - s.tx[d0];
  f.dy = s.ty[last] - s.ty[d0];
  f.dh = s.th_deg[last] - s.th_deg[d0];
  f.ex = f.x - f.dx;
  f.ey = f.y - f.dy;
  f.eh = f.h - f.dh;
  return f;
}

void record_steps(CaseAcc& ca, const Sim& s, const Track& tr, std::size_t d0, bool envelopes) {
  if (!envelopes) return;
  std::vector<double> ex(tr.x_m.size()), eh(tr.x_m.size());
  for (std::size_t i = 0; i < tr.x_m.size(); ++i) {
    ex[i] = tr.x_m[i] - (s.tx[d0 + i] - s.tx[d0]);
    eh[i] = tr.heading_deg[i] - (s.th_deg[d0 + i] - s.th_deg[d0]);
  }
  ca.err_x.push_back(std::move(ex));
  ca.err_h.push_back(std::move(eh));
}

Envelope make_envelope(const CaseAcc& ca, const Options& opt) {
  Envelope e;
  e.case_name = ca.c.name;
  if (ca.err_x.empty()) return e;
  const std::size_t n = ca.err_x.front().size();
  std::vector<double> col;
  for (std::size_t k = 0; k < n; ++k) {
    e.t_s.push_back(ca.dt * static_cast<double>(k));
    for (int which = 0; which < 2; ++which) {
      const auto& src = which == 0 ? ca.err_x : ca.err_h;
      col.clear();
      for (const auto& r : src) col.push_back(k < r.size() ? r[k] : r.back());
      const Stat st = compute_stat(col);
      std::sort(col.begin(), col.end());
      const double p05 = percentile_sorted(col, 5.0), p95 = percentile_sorted(col, 95.0);
      if (which == 0) {
        e.x_std_m.push_back(st.std);
        e.x_p05_m.push_back(p05);
        e.x_p95_m.push_back(p95);
      } else {
        e.heading_std_deg.push_back(st.std);
        e.heading_p05_deg.push_back(p05);
        e.heading_p95_deg.push_back(p95);
      }
    }
  }
  if (ca.want_theory && ca.tb) {
    const ModelNoise mn = model_noise(*ca.tb, opt.switches, opt.params);
    theory::LegacyPlan plan{ca.dt, cal_points(*ca.tb), n};
    if (ca.theory_x) {
      e.theory_x_sigma_m = theory::legacy_position_sigma(mn.accel_all, plan);
      e.theory_x_white_m = theory::legacy_position_sigma(mn.accel_white, plan);
    }
    const auto hs = theory::legacy_heading_sigma(mn.gyro_all, plan);
    const auto hw = theory::legacy_heading_sigma(mn.gyro_white, plan);
    for (double v : hs) e.theory_heading_sigma_deg.push_back(units::rad_to_deg(v));
    for (double v : hw) e.theory_heading_white_deg.push_back(units::rad_to_deg(v));
  }
  return e;
}

void finish_cases(Result& res, std::vector<CaseAcc>& accs, const Options& opt) {
  for (auto& ca : accs) {
    for (auto& m : ca.c.metrics) m.stat = compute_stat(m.values);
    if (!ca.err_x.empty()) res.envelopes.push_back(make_envelope(ca, opt));
    res.cases.push_back(std::move(ca.c));
  }
}

double stat_of(const Result& r, std::size_t ci, const std::string& key, double Stat::*field) {
  if (ci >= r.cases.size()) return std::numeric_limits<double>::quiet_NaN();
  const Metric* m = r.cases[ci].find(key);
  return m ? m->stat.*field : std::numeric_limits<double>::quiet_NaN();
}

void progress(const Options& opt, std::size_t done, std::size_t total) {
  if (opt.progress) opt.progress(done, total);
}

// Navigator methods get the twin's configuration (nav_config) and, when asked, the still events.
NavigatorAids aids_of(const Options& opt, const nav::NavConfig& nc) { return NavigatorAids{&nc, opt.still_events}; }

// The beside method's case for main case `main`: same name with the method in brackets.
CaseAcc beside_case(const Options& opt, const CaseAcc& main) {
  CaseAcc b;
  b.c = main.c;
  b.c.name += " [" + opt.beside->name + "]";
  b.c.method = opt.beside->name;
  b.c.metrics.clear();
  b.dt = main.dt;
  b.tb = main.tb;
  b.want_theory = false;
  return b;
}

// Frames a trajectory must cover: generous for timing gaps.
double duration_for(std::size_t frames, const sensor::TestBedConfig& tb) {
  const double worst = std::isfinite(tb.sample_interval_max_s) ? tb.sample_interval_max_s : 2 * tb.sample_interval_s;
  return static_cast<double>(frames) * std::max(worst, tb.sample_interval_s) + 5.0;
}

bool threshold_applied(const Method& m, bool report_threshold_on) {
  return m.variant == Variant::legacy_threshold || (m.variant == Variant::legacy && report_threshold_on);
}

double case_threshold(const Method& m, bool report_threshold_on) {
  if (m.variant == Variant::legacy) return report_threshold_on ? kReportThreshold_mps2 : 0.0;
  return 0.0;  // the forced variants decide inside process()
}

// Start of the data (after 2M calibration frames) in trajectory time, s, plus a margin before motion.
double motion_start_s(const sensor::TestBedConfig& tb, double margin_s) {
  return static_cast<double>(2 * cal_points(tb)) * tb.sample_interval_s + margin_s;
}

void add_theory_rows(Result& res, const sensor::TestBedConfig& tb, const Options& opt, std::size_t points,
                     const std::string& tag) {
  const theory::TestBedTheory th = theory::theory_from_testbed(tb);
  const double T = th.dt_s * static_cast<double>(points - 1);
  const double Na = th.accel.N_si_sqrt_s, Ng = th.gyro.N_si_sqrt_s;
  const std::string sfx = " [" + tag + "]";
  res.theory.push_back({"accel RC bandwidth" + sfx, "1/(2 pi R C)", th.accel.bandwidth_hz, "Hz"});
  res.theory.push_back({"accel sampled sigma" + sfx, "n sqrt(pi/2 f_c)", th.accel.sampled.sigma_si, "m/s^2"});
  res.theory.push_back({"accel lag-1 correlation" + sfx, "exp(-2 pi f_c dt)", th.accel.sampled.rho, ""});
  res.theory.push_back({"accel N (sampled, rectangle rule)" + sfx, "sigma sqrt(dt (1+rho)/(1-rho))", Na, "m/s/sqrt(s)"});
  res.theory.push_back({"accel N (continuous)" + sfx, "n / sqrt(2)", th.accel.N_continuous_si_sqrt_s, "m/s/sqrt(s)"});
  res.theory.push_back({"position sigma, white, bias known" + sfx, "N T^1.5 / sqrt(3)",
                        theory::position_sigma_white(Na, T), "m"});
  const ModelNoise mn = model_noise(tb, opt.switches, opt.params);
  theory::LegacyPlan plan{th.dt_s, cal_points(tb), points};
  res.theory.push_back({"position sigma, white, 50-point bias" + sfx, "exact legacy sum",
                        theory::legacy_position_sigma(mn.accel_white, plan).back(), "m"});
  res.theory.push_back({"position sigma, all modelled noise, 50-point bias" + sfx,
                        "exact legacy sum (white+GM bias+spikes+quantisation)",
                        theory::legacy_position_sigma(mn.accel_all, plan).back(), "m"});
  res.theory.push_back({"position from 1 LSB residual bias" + sfx, "q T^2 / 2", theory::position_from_bias(th.accel.lsb_si, T), "m"});
  res.theory.push_back({"position sigma, quantisation if dithered" + sfx, "(q/sqrt(12)) sqrt(dt) T^1.5/sqrt(3)",
                        theory::position_sigma_white(theory::quantisation_sigma(th.accel.lsb_si) * std::sqrt(th.dt_s), T), "m"});
  res.theory.push_back({"gyro N (sampled)" + sfx, "sigma sqrt(dt (1+rho)/(1-rho))", units::rad_to_deg(Ng), "deg/sqrt(s)"});
  res.theory.push_back({"heading sigma, white, bias known" + sfx, "N sqrt(T)", units::rad_to_deg(theory::heading_sigma_white(Ng, T)), "deg"});
  res.theory.push_back({"heading sigma, all modelled noise, 50-point bias" + sfx, "exact legacy sum",
                        units::rad_to_deg(theory::legacy_heading_sigma(mn.gyro_all, plan).back()), "deg"});
  res.theory.push_back({"heading from 1 LSB residual bias" + sfx, "q T", units::rad_to_deg(theory::heading_from_bias(th.gyro.lsb_si, T)), "deg"});
  res.theory.push_back({"record length" + sfx, "(points - 1) dt", T, "s"});
}

// ---------------------------------------------------------------------------------------------------
// Experiments.

Result stationary(const Options& opt) {
  Result res;
  res.experiment = "stationary";
  res.description = "Report 6.2 / Table 5: still unit, 250 points (~41 s) after 2 x 50 calibration points";
  const Method m = opt.method.value_or(method(Variant::legacy));
  const std::size_t P = 250;
  struct Def { std::string name; const sensor::TestBedConfig* tb; bool threshold; std::string ref; };
  const std::vector<Def> defs{
      {"final, threshold 0.15 m/s^2", &opt.testbed, true, "Table 5"},
      {"final, no threshold", &opt.testbed, false, "6.6"},
      {"initial test (no 1 Hz capacitors)", &opt.testbed_initial, false, "6.2 Figure 26"},
  };
  std::vector<CaseAcc> accs(defs.size());
  const std::size_t M = cal_points(opt.testbed);
  for (std::size_t i = 0; i < defs.size(); ++i) {
    accs[i].c.name = defs[i].name;
    accs[i].c.method = m.name;
    accs[i].c.profile = defs[i].tb->name;
    accs[i].c.report_ref = defs[i].ref;
    accs[i].dt = defs[i].tb->sample_interval_s;
    accs[i].tb = defs[i].tb;
    // Free-integration theory does not apply through the threshold (heading is not thresholded).
    accs[i].theory_x = !threshold_applied(m, defs[i].threshold);
  }
  const std::size_t frames = 2 * M + P;
  const std::shared_ptr<const Trajectory> traj = sim::make_stationary(duration_for(frames, opt.testbed));
  std::size_t kept0 = 0, kept1 = 0;
  const legacy::Params pf = legacy::params_from_testbed(opt.testbed);
  const legacy::Params pi = legacy::params_from_testbed(opt.testbed_initial);
  const nav::NavConfig nf = twin_nav_config(opt.testbed, opt.switches, opt.params);
  const nav::NavConfig ni = twin_nav_config(opt.testbed_initial, opt.switches, opt.params);
  std::vector<CaseAcc> bes;
  if (opt.beside) bes.push_back(beside_case(opt, accs[0]));
  for (std::size_t r = 0; r < opt.runs; ++r) {
    const std::uint64_t seed = sim::derive_seed(opt.seed, r);
    const Sim sf = simulate(opt.testbed, traj, opt, opt.switches, seed, frames);
    const Sim si = simulate(opt.testbed_initial, traj, opt, opt.switches, seed, frames);
    for (std::size_t i = 0; i < defs.size(); ++i) {
      const Sim& s = defs[i].tb == &opt.testbed ? sf : si;
      const legacy::Params& p = defs[i].tb == &opt.testbed ? pf : pi;
      const NavigatorAids aids = aids_of(opt, defs[i].tb == &opt.testbed ? nf : ni);
      const auto add = [&](CaseAcc& ca, const Method& mm) {
        const Track tr = process(s.rec, mm, p, M, case_threshold(mm, defs[i].threshold), aids);
        const Final f = final_of(s, tr, 2 * M);
        ca.add("x_final_m", "X final", "m", f.ex);
        ca.add("y_final_m", "Y final", "m", f.ey);
        ca.add("heading_final_deg", "Gyro final", "deg", f.eh);
        ca.add("radial_m", "|P| final", "m", std::hypot(f.ex, f.ey));
        return tr;
      };
      const Track tr = add(accs[i], m);
      if (i == 0 && opt.beside) add(bes[0], *opt.beside);
      record_steps(accs[i], s, tr, 2 * M, opt.envelopes);
      if (i == 0) keep_trace(res, opt, r, defs[i].name, s, tr, 2 * M, kept0);
      if (i == 1) keep_trace(res, opt, r, defs[i].name, s, tr, 2 * M, kept1);
    }
    progress(opt, r + 1, opt.runs);
  }
  finish_cases(res, accs, opt);
  res.method = m.name;
  res.profile = opt.testbed.name;
  const auto S = [&](std::size_t c, const char* k) { return stat_of(res, c, k, &Stat::mean_abs); };
  res.summary = {
      {"mean_abs_x_m", S(0, "x_final_m")},
      {"mean_abs_y_m", S(0, "y_final_m")},
      {"mean_abs_heading_deg", S(0, "heading_final_deg")},
      {"zero_fraction_x", stat_of(res, 0, "x_final_m", &Stat::zero_fraction)},
      {"zero_fraction_y", stat_of(res, 0, "y_final_m", &Stat::zero_fraction)},
      {"nothreshold_mean_abs_x_m", S(1, "x_final_m")},
      {"nothreshold_mean_abs_y_m", S(1, "y_final_m")},
      {"nothreshold_std_x_m", stat_of(res, 1, "x_final_m", &Stat::std)},
      {"initial_mean_abs_x_m", S(2, "x_final_m")},
      {"initial_mean_abs_y_m", S(2, "y_final_m")},
      {"initial_mean_abs_heading_deg", S(2, "heading_final_deg")},
  };
  if (opt.beside) {
    finish_cases(res, bes, opt);
    const std::string b = opt.beside->name + "_";
    for (std::size_t c : {std::size_t{0}, std::size_t{3}}) {
      const std::string pre = c == 0 ? "" : b;
      res.summary.push_back({pre + "p95_radial_m", stat_of(res, c, "radial_m", &Stat::p95_abs)});
      res.summary.push_back({pre + "p95_abs_heading_deg", stat_of(res, c, "heading_final_deg", &Stat::p95_abs)});
      if (c == 3) {
        res.summary.push_back({b + "mean_abs_x_m", S(3, "x_final_m")});
        res.summary.push_back({b + "mean_abs_y_m", S(3, "y_final_m")});
      }
    }
  }
  add_theory_rows(res, opt.testbed, opt, P, opt.testbed.name);
  add_theory_rows(res, opt.testbed_initial, opt, P, opt.testbed_initial.name);
  return res;
}

Result rotary(const Options& opt) {
  Result res;
  res.experiment = "rotary";
  res.description = "Report 6.3 / Table 6: SR50 stage, -90/+90 deg at 2 deg/s (alternating), 300 points";
  const Method m = opt.method.value_or(method(Variant::legacy));
  const std::size_t P = 300, M = cal_points(opt.testbed);
  const std::size_t frames = 2 * M + P;
  std::array<std::shared_ptr<const Trajectory>, 2> traj;
  for (int k = 0; k < 2; ++k) {
    sim::RotaryParams rp;
    rp.angle_rad = units::deg_to_rad(k == 0 ? -90.0 : 90.0);
    rp.rate_radps = units::dps_to_radps(2.0);
    rp.common.preroll_s = motion_start_s(opt.testbed, 1.0);
    rp.hold_s = duration_for(frames, opt.testbed);
    traj[static_cast<std::size_t>(k)] = sim::make_rotary(rp);
  }
  std::vector<CaseAcc> accs(1);
  accs[0].c = Case{"+-90 deg at 2 deg/s", m.name, opt.testbed.name, "Table 6", {}};
  accs[0].dt = opt.testbed.sample_interval_s;
  accs[0].tb = &opt.testbed;
  const legacy::Params p = legacy::params_from_testbed(opt.testbed);
  const nav::NavConfig nc = twin_nav_config(opt.testbed, opt.switches, opt.params);
  std::vector<CaseAcc> bes;
  if (opt.beside) bes.push_back(beside_case(opt, accs[0]));
  std::size_t kept = 0;
  for (std::size_t r = 0; r < opt.runs; ++r) {
    const Sim s = simulate(opt.testbed, traj[r % 2], opt, opt.switches, sim::derive_seed(opt.seed, r), frames);
    const double expected = r % 2 == 0 ? -90.0 : 90.0;
    const auto add = [&](CaseAcc& ca, const Method& mm) {
      const Track t = process(s.rec, mm, p, M, case_threshold(mm, true), aids_of(opt, nc));
      const Final f = final_of(s, t, 2 * M);
      ca.add("expected_deg", "Expected", "deg", expected);
      ca.add("final_deg", "Actual final", "deg", f.h);
      ca.add("error_deg", "Error", "deg", f.h - expected);
      ca.add("pct_error", "Error", "%", 100.0 * std::abs(f.h - expected) / 90.0);
      return t;
    };
    const Track tr = add(accs[0], m);
    if (opt.beside) add(bes[0], *opt.beside);
    record_steps(accs[0], s, tr, 2 * M, opt.envelopes);
    keep_trace(res, opt, r, accs[0].c.name, s, tr, 2 * M, kept);
    progress(opt, r + 1, opt.runs);
  }
  accs[0].theory_x = !threshold_applied(m, true);
  finish_cases(res, accs, opt);
  res.method = m.name;
  res.profile = opt.testbed.name;
  // The report's maximum is over 10 tests; the maximum over N runs grows with N, so also give the mean
  // of the maxima of consecutive blocks of 10 runs (NaN with fewer than 10 runs).
  double block_max = std::numeric_limits<double>::quiet_NaN();
  if (const Metric* pe = res.cases[0].find("pct_error"); pe && pe->values.size() >= 10) {
    double sum = 0.0;
    std::size_t blocks = 0;
    for (std::size_t b = 0; b + 10 <= pe->values.size(); b += 10, ++blocks)
      sum += *std::max_element(pe->values.begin() + static_cast<std::ptrdiff_t>(b),
                               pe->values.begin() + static_cast<std::ptrdiff_t>(b + 10));
    block_max = sum / static_cast<double>(blocks);
  }
  res.summary = {
      {"mean_abs_error_deg", stat_of(res, 0, "error_deg", &Stat::mean_abs)},
      {"max_pct_error", stat_of(res, 0, "pct_error", &Stat::max_abs)},
      {"max_pct_error_per_10_runs", block_max},
      {"mean_pct_error", stat_of(res, 0, "pct_error", &Stat::mean)},
      {"p95_pct_error", stat_of(res, 0, "pct_error", &Stat::p95_abs)},
      {"std_error_deg", stat_of(res, 0, "error_deg", &Stat::std)},
  };
  if (opt.beside) {
    finish_cases(res, bes, opt);
    const std::string b = opt.beside->name + "_";
    res.summary.push_back({"p95_abs_error_deg", stat_of(res, 0, "error_deg", &Stat::p95_abs)});
    res.summary.push_back({b + "p95_abs_error_deg", stat_of(res, 1, "error_deg", &Stat::p95_abs)});
    res.summary.push_back({b + "mean_abs_error_deg", stat_of(res, 1, "error_deg", &Stat::mean_abs)});
    res.summary.push_back({b + "max_pct_error", stat_of(res, 1, "pct_error", &Stat::max_abs)});
  }
  const auto& g = opt.testbed.gyroscope.sensitivity_V_per_si;
  if (g.has_min() && g.has_max() && g.nominal() != 0.0)
    res.theory.push_back({"scale-factor spread x 90 deg", "(max - min) / 6 / typ * 90",
                          (g.max - g.min) / 6.0 / g.nominal() * 90.0, "deg"});
  add_theory_rows(res, opt.testbed, opt, P, opt.testbed.name);
  res.notes.push_back("pct_error = |final - expected| / 90 deg; expected alternates -90 (even runs), +90 (odd)");
  return res;
}

Result track_1d(const Options& opt) {
  Result res;
  res.experiment = "track-1d";
  res.description = "Report 6.4 / Table 7: cart on the 227 cm track, 1.1 m moves in 6 s along +-X and +-Y, 50 points";
  const Method m = opt.method.value_or(method(Variant::legacy));
  const std::size_t P = 50, M = cal_points(opt.testbed), frames = 2 * M + P;
  const double dist = 1.1;
  struct Def { const char* name; sim::CartAxis axis; int along; double sign; };
  const std::vector<Def> defs{{"+X", sim::CartAxis::plus_x, 0, 1.0}, {"-X", sim::CartAxis::minus_x, 0, -1.0},
                              {"+Y", sim::CartAxis::plus_y, 1, 1.0}, {"-Y", sim::CartAxis::minus_y, 1, -1.0}};
  const legacy::Params p = legacy::params_from_testbed(opt.testbed);
  const nav::NavConfig nc = twin_nav_config(opt.testbed, opt.switches, opt.params);
  std::vector<CaseAcc> accs(defs.size());
  for (std::size_t i = 0; i < defs.size(); ++i) {
    std::size_t kept = 0;
    accs[i].c = Case{defs[i].name, m.name, opt.testbed.name, "Table 7", {}};
    accs[i].dt = opt.testbed.sample_interval_s;
    accs[i].tb = &opt.testbed;
    accs[i].want_theory = false;
    sim::CartParams cp;
    cp.axis = defs[i].axis;
    cp.distance_m = dist;
    cp.duration_s = 6.0;
    cp.ramp_s = 1.5;
    cp.common.preroll_s = motion_start_s(opt.testbed, 0.5);
    cp.common.postroll_s = duration_for(frames, opt.testbed);
    const std::shared_ptr<const Trajectory> traj = sim::make_cart(cp);
    for (std::size_t r = 0; r < opt.runs; ++r) {
      const Sim s = simulate(opt.testbed, traj, opt, opt.switches, sim::derive_seed(opt.seed, r + 1000003 * i), frames);
      const Track tr = process(s.rec, m, p, M, case_threshold(m, true), aids_of(opt, nc));
      const Final f = final_of(s, tr, 2 * M);
      const double along_est = defs[i].along == 0 ? f.x : f.y, along_true = defs[i].along == 0 ? f.dx : f.dy;
      const double cross_est = defs[i].along == 0 ? f.y : f.x;
      accs[i].add("expected_m", "Expected", "m", along_true);
      accs[i].add("actual_m", "Actual", "m", along_est);
      accs[i].add("along_error_m", "Along error", "m", along_est - along_true);
      accs[i].add("cross_m", "Cross-axis", "m", cross_est);
      accs[i].add("pct_error", "Along error", "%", 100.0 * std::abs(along_est - along_true) / std::abs(along_true));
      record_steps(accs[i], s, tr, 2 * M, opt.envelopes);
      keep_trace(res, opt, r, defs[i].name, s, tr, 2 * M, kept);
      if (r + 1 == opt.runs || (r + 1) % 10 == 0) progress(opt, i * opt.runs + r + 1, defs.size() * opt.runs);
    }
  }
  finish_cases(res, accs, opt);
  res.method = m.name;
  res.profile = opt.testbed.name;
  std::vector<double> along, cross, pct;
  for (const auto& c : res.cases) {
    for (double v : c.find("along_error_m")->values) along.push_back(v);
    for (double v : c.find("cross_m")->values) cross.push_back(v);
    for (double v : c.find("pct_error")->values) pct.push_back(v);
  }
  const Stat sa = compute_stat(along), sc = compute_stat(cross), sp = compute_stat(pct);
  res.summary = {{"mean_abs_along_error_m", sa.mean_abs}, {"mean_abs_cross_m", sc.mean_abs},
                 {"mean_pct_error", sp.mean}, {"max_pct_error", sp.max_abs}};
  return res;
}

Result planar_2d(const Options& opt) {
  Result res;
  res.experiment = "planar-2d";
  res.description = "Report 6.5 / Table 8: simultaneous (0.91, -0.91) m move (50 points) and the 0.91 m square "
                    "(6 s legs, 3 s stops, 230 points)";
  const Method m = opt.method.value_or(method(Variant::legacy));
  const std::size_t M = cal_points(opt.testbed);
  const legacy::Params p = legacy::params_from_testbed(opt.testbed);
  struct Def { std::string name; std::size_t points; std::shared_ptr<const Trajectory> traj; };
  std::vector<Def> defs;
  {
    sim::CartXYParams xy;
    xy.dx_m = 0.91;
    xy.dy_m = -0.91;
    xy.duration_s = 6.0;
    xy.ramp_s = 1.5;
    xy.common.preroll_s = motion_start_s(opt.testbed, 0.5);
    xy.common.postroll_s = duration_for(2 * M + 50, opt.testbed);
    defs.push_back({"simultaneous X/Y", 50, sim::make_cart_xy(xy)});
    sim::SquareParams sq;
    sq.side_m = 0.91;
    sq.leg_duration_s = 6.0;
    sq.ramp_s = 1.5;
    sq.corner_stop_s = 3.0;
    sq.common.preroll_s = motion_start_s(opt.testbed, 1.0);
    sq.common.postroll_s = duration_for(2 * M + 230, opt.testbed);
    defs.push_back({"square", 230, sim::make_square(sq)});
  }
  std::vector<CaseAcc> accs(defs.size());
  const nav::NavConfig nc = twin_nav_config(opt.testbed, opt.switches, opt.params);
  std::vector<CaseAcc> bes;
  for (std::size_t i = 0; i < defs.size(); ++i) {
    accs[i].c = Case{defs[i].name, m.name, opt.testbed.name, "Table 8", {}};
    accs[i].dt = opt.testbed.sample_interval_s;
    accs[i].tb = &opt.testbed;
    accs[i].want_theory = false;
    if (opt.beside && i == 1) bes.push_back(beside_case(opt, accs[i]));
    std::size_t kept = 0;
    for (std::size_t r = 0; r < opt.runs; ++r) {
      const Sim s = simulate(opt.testbed, defs[i].traj, opt, opt.switches,
                             sim::derive_seed(opt.seed, r + 1000003 * i), 2 * M + defs[i].points);
      const auto add = [&](CaseAcc& ca, const Method& mm) {
        const Track t = process(s.rec, mm, p, M, case_threshold(mm, true), aids_of(opt, nc));
        const Final f = final_of(s, t, 2 * M);
        ca.add("expected_x_m", "Expected X", "m", f.dx);
        ca.add("actual_x_m", "Actual X", "m", f.x);
        ca.add("expected_y_m", "Expected Y", "m", f.dy);
        ca.add("actual_y_m", "Actual Y", "m", f.y);
        ca.add("final_error_m", "|error|", "m", std::hypot(f.ex, f.ey));
        return t;
      };
      const Track tr = add(accs[i], m);
      if (opt.beside && i == 1) add(bes[0], *opt.beside);
      record_steps(accs[i], s, tr, 2 * M, opt.envelopes);
      keep_trace(res, opt, r, defs[i].name, s, tr, 2 * M, kept);
      progress(opt, i * opt.runs + r + 1, defs.size() * opt.runs);
    }
  }
  finish_cases(res, accs, opt);
  res.method = m.name;
  res.profile = opt.testbed.name;
  res.summary = {
      {"mean_final_error_m", stat_of(res, 1, "final_error_m", &Stat::mean)},
      {"p95_final_error_m", stat_of(res, 1, "final_error_m", &Stat::p95_abs)},
      {"simultaneous_mean_final_error_m", stat_of(res, 0, "final_error_m", &Stat::mean)},
  };
  if (opt.beside) {
    finish_cases(res, bes, opt);
    const std::string b = opt.beside->name + "_";
    res.summary.push_back({b + "mean_final_error_m", stat_of(res, 2, "final_error_m", &Stat::mean)});
    res.summary.push_back({b + "p95_final_error_m", stat_of(res, 2, "final_error_m", &Stat::p95_abs)});
  }
  return res;
}

Result bias_analysis(const Options& opt) {
  Result res;
  res.experiment = "bias-analysis";
  res.description = "Report 6.6: still unit, 250 points, no threshold: 50-point software bias vs whole-record "
                    "bias vs recalibration every 50 points; timing jitter on vs off";
  const std::size_t P = 250, M = cal_points(opt.testbed), frames = 2 * M + P;
  const Method jm = opt.method.value_or(method(Variant::legacy_nothreshold));
  const std::shared_ptr<const Trajectory> traj = sim::make_stationary(duration_for(frames, opt.testbed));
  const legacy::Params p = legacy::params_from_testbed(opt.testbed);
  struct Def { std::string name; Method m; bool ideal_timing; };
  const std::vector<Def> defs{{"software bias (50 points)", method(Variant::legacy_nothreshold), false},
                              {"whole-record bias", method(Variant::whole_bias), false},
                              {"recalibrated every 50 points", method(Variant::recal_50), false},
                              {"ideal timing (no jitter, no gaps)", jm, true}};
  std::vector<CaseAcc> accs(defs.size());
  for (std::size_t i = 0; i < defs.size(); ++i) {
    accs[i].c = Case{defs[i].name, defs[i].m.name, opt.testbed.name, "6.6", {}};
    accs[i].dt = opt.testbed.sample_interval_s;
    accs[i].tb = &opt.testbed;
    accs[i].want_theory = i == 0;
  }
  sim::ErrorSwitches ideal = opt.switches;
  ideal.timing_jitter = false;
  ideal.timing_gaps = false;
  const nav::NavConfig nc = twin_nav_config(opt.testbed, opt.switches, opt.params);
  std::vector<double> bias_diff_mV, block_dev_mV, gyro_bias_diff_mV;
  std::size_t kept = 0;
  const double vpc = p.volts_per_count();
  for (std::size_t r = 0; r < opt.runs; ++r) {
    const std::uint64_t seed = sim::derive_seed(opt.seed, r);
    const Sim s = simulate(opt.testbed, traj, opt, opt.switches, seed, frames);
    const Sim si = simulate(opt.testbed, traj, opt, ideal, seed, frames);
    for (std::size_t i = 0; i < defs.size(); ++i) {
      const Sim& use = defs[i].ideal_timing ? si : s;
      const Track tr = process(use.rec, defs[i].m, p, M, 0.0, aids_of(opt, nc));
      const Final f = final_of(use, tr, 2 * M);
      accs[i].add("x_final_m", "X final", "m", f.ex);
      accs[i].add("y_final_m", "Y final", "m", f.ey);
      accs[i].add("heading_final_deg", "Gyro final", "deg", f.eh);
      record_steps(accs[i], use, tr, 2 * M, opt.envelopes);
      if (i == 0) keep_trace(res, opt, r, defs[i].name, use, tr, 2 * M, kept);
    }
    // Figure 42 and 45-47: software bias vs whole-record bias; 50-point block means.
    const auto mean = [](const std::vector<double>& v, std::size_t b, std::size_t e) {
      double sum = 0.0;
      for (std::size_t k = b; k < e; ++k) sum += v[k];
      return sum / static_cast<double>(e - b);
    };
    const double whole_x = mean(s.rec.acc_x_counts, 2 * M, frames) * vpc;
    bias_diff_mV.push_back(units::V_to_mV(mean(s.rec.acc_x_counts, M, 2 * M) * vpc - whole_x));
    gyro_bias_diff_mV.push_back(units::V_to_mV((mean(s.rec.gyro_counts, 0, M) - mean(s.rec.gyro_counts, 2 * M, frames)) * vpc));
    double dev = 0.0;
    for (std::size_t b = 2 * M; b + 50 <= frames; b += 50)
      dev = std::max(dev, std::abs(mean(s.rec.acc_x_counts, b, b + 50) * vpc - whole_x));
    block_dev_mV.push_back(units::V_to_mV(dev));
    progress(opt, r + 1, opt.runs);
  }
  finish_cases(res, accs, opt);
  Case extra{"bias estimates (acc X, gyro)", "", opt.testbed.name, "6.6 Figures 42, 45-47", {}};
  extra.metrics.push_back(Metric{"acc_x_bias_difference_mV", "50-pt - whole (acc X)", "mV", bias_diff_mV, compute_stat(bias_diff_mV)});
  extra.metrics.push_back(Metric{"acc_x_block_deviation_mV", "max |block - whole| (acc X)", "mV", block_dev_mV, compute_stat(block_dev_mV)});
  extra.metrics.push_back(Metric{"gyro_bias_difference_mV", "50-pt - whole (gyro)", "mV", gyro_bias_diff_mV, compute_stat(gyro_bias_diff_mV)});
  res.cases.push_back(std::move(extra));
  res.method = "legacy-nothreshold";
  res.profile = opt.testbed.name;
  const auto S = [&](std::size_t c, const char* k) { return stat_of(res, c, k, &Stat::mean_abs); };
  res.summary = {
      {"software_bias_mean_abs_x_m", S(0, "x_final_m")},
      {"whole_bias_mean_abs_x_m", S(1, "x_final_m")},
      {"recal_50_mean_abs_x_m", S(2, "x_final_m")},
      {"ideal_timing_mean_abs_x_m", S(3, "x_final_m")},
      {"software_bias_mean_abs_heading_deg", S(0, "heading_final_deg")},
      {"whole_bias_mean_abs_heading_deg", S(1, "heading_final_deg")},
      {"mean_abs_bias_difference_mV", S(4, "acc_x_bias_difference_mV")},
      {"mean_block_deviation_mV", stat_of(res, 4, "acc_x_block_deviation_mV", &Stat::mean)},
  };
  res.notes.push_back("the ideal-timing case uses the same seed per run (same unit and noise), timing jitter and "
                      "gaps switched off, processed by " + jm.name);
  add_theory_rows(res, opt.testbed, opt, P, opt.testbed.name);
  return res;
}

Result spec_tests(const Options& opt) {
  Result res;
  res.experiment = "spec-tests";
  res.description = "Report 6.7 / Tables 9-14: zero-g bias (100 samples), +-1 g sensitivity by tilting, gyro null, "
                    "gyro sensitivity at -2 deg/s on the stage, gyro self-test";
  const auto& tb = opt.testbed;
  const double vpc = tb.adc.volts_per_count();
  const std::size_t N = 100;
  const double dur = duration_for(N, tb);
  const double half_pi = std::numbers::pi / 2.0;
  const std::shared_ptr<const Trajectory> level = std::make_shared<TiltTrajectory>(0.0, 0.0, dur);
  const std::shared_ptr<const Trajectory> x_up = std::make_shared<TiltTrajectory>(0.0, half_pi, dur);
  const std::shared_ptr<const Trajectory> x_down = std::make_shared<TiltTrajectory>(0.0, -half_pi, dur);
  const std::shared_ptr<const Trajectory> y_up = std::make_shared<TiltTrajectory>(-half_pi, 0.0, dur);
  const std::shared_ptr<const Trajectory> y_down = std::make_shared<TiltTrajectory>(half_pi, 0.0, dur);
  sim::RotaryParams rp;
  rp.angle_rad = units::deg_to_rad(-60.0);
  rp.rate_radps = units::dps_to_radps(2.0);
  rp.common.preroll_s = static_cast<double>(N) * tb.sample_interval_s + 2.0;
  rp.hold_s = 5.0;
  const std::shared_ptr<const Trajectory> stage = sim::make_rotary(rp);
  const std::size_t stage_frames = std::min<std::size_t>(
      static_cast<std::size_t>((rp.common.preroll_s + 30.0) / tb.sample_interval_s), 2 * N + 60);
  CaseAcc ca;
  ca.c = Case{"unit under test", "", tb.name, "Tables 9-14", {}};
  ca.want_theory = false;
  sim::ErrorSwitches sw = opt.switches;
  sw.board_tilt = false;  // the breadboard is held against a reference surface for these tests
  const auto& st_list = tb.gyroscope.self_tests;
  for (std::size_t r = 0; r < opt.runs; ++r) {
    const std::uint64_t seed = sim::derive_seed(opt.seed, r);
    const auto volts = [&](const Sim& s, int ch, double& mn, double& mx) {
      const auto& v = ch == 0 ? s.rec.acc_x_counts : ch == 1 ? s.rec.acc_y_counts : s.rec.gyro_counts;
      double sum = 0.0;
      mn = v.front() * vpc;
      mx = mn;
      for (double c : v) {
        sum += c * vpc;
        mn = std::min(mn, c * vpc);
        mx = std::max(mx, c * vpc);
      }
      return sum / static_cast<double>(v.size());
    };
    double mn = 0, mx = 0;
    const Sim lv = simulate(tb, level, opt, sw, seed, N);
    const double ax0 = volts(lv, 0, mn, mx);
    ca.add("acc_x_zero_ave_V", "X 0 g ave", "V", ax0);
    ca.add("acc_x_zero_max_V", "X 0 g max", "V", mx);
    ca.add("acc_x_zero_min_V", "X 0 g min", "V", mn);
    const double ay0 = volts(lv, 1, mn, mx);
    ca.add("acc_y_zero_ave_V", "Y 0 g ave", "V", ay0);
    ca.add("acc_y_zero_max_V", "Y 0 g max", "V", mx);
    ca.add("acc_y_zero_min_V", "Y 0 g min", "V", mn);
    const double xp = volts(simulate(tb, x_up, opt, sw, seed, N), 0, mn, mx);
    const double xm = volts(simulate(tb, x_down, opt, sw, seed, N), 0, mn, mx);
    const double yp = volts(simulate(tb, y_up, opt, sw, seed, N), 1, mn, mx);
    const double ym = volts(simulate(tb, y_down, opt, sw, seed, N), 1, mn, mx);
    ca.add("acc_x_plus1g_V", "X +1 g", "V", xp);
    ca.add("acc_x_minus1g_V", "X -1 g", "V", xm);
    ca.add("acc_y_plus1g_V", "Y +1 g", "V", yp);
    ca.add("acc_y_minus1g_V", "Y -1 g", "V", ym);
    ca.add("acc_x_sensitivity_mV_per_g", "X sensitivity", "mV/g", units::V_to_mV(0.5 * (xp - xm)));
    ca.add("acc_y_sensitivity_mV_per_g", "Y sensitivity", "mV/g", units::V_to_mV(0.5 * (yp - ym)));
    const double null_V = volts(lv, 2, mn, mx);
    ca.add("gyro_null_V", "Gyro null", "V", null_V);
    // Rate table (Table 13): still mean, then mean over the samples at the constant -2 deg/s.
    const Sim stg = simulate(tb, stage, opt, sw, seed, stage_frames);
    double still = 0.0, turning = 0.0;
    std::size_t ns = 0, nt = 0;
    for (std::size_t i = 0; i < stg.rec.size(); ++i) {
      const double v = stg.rec.gyro_counts[i] * vpc;
      if (i < N) {
        still += v;
        ++ns;
      } else if (std::abs(stg.trate_dps[i] + 2.0) < 1e-9) {
        turning += v;
        ++nt;
      }
    }
    still /= static_cast<double>(std::max<std::size_t>(ns, 1));
    turning /= static_cast<double>(std::max<std::size_t>(nt, 1));
    ca.add("gyro_zero_rotation_V", "Zero rotation", "V", still);
    ca.add("gyro_minus2dps_V", "-2 deg/s output", "V", turning);
    ca.add("gyro_sensitivity_mV_per_dps", "Gyro sensitivity", "mV/(deg/s)", units::V_to_mV(std::abs(still - turning) / 2.0));
    // Self-test (Table 14): the simulator has no ST pins, so the response is drawn here from the
    // datasheet figure (truncated normal, sigma = (max - min) / 6) and read through the ADC.
    sim::Engine eng = sim::make_engine(seed, 977);
    for (std::size_t k = 0; k < st_list.size() && k < 2; ++k) {
      const auto& rr = st_list[k].response_V;
      double resp = rr.nominal();
      if (rr.has_min() && rr.has_max()) {
        std::normal_distribution<double> nd(resp, (rr.max - rr.min) / 6.0);
        do resp = nd(eng);
        while (resp < rr.min || resp > rr.max);
      }
      const double high = std::round((null_V + resp) / vpc) * vpc;
      ca.add(k == 0 ? "st1_difference_V" : "st2_difference_V", k == 0 ? "ST1 change" : "ST2 change", "V", high - null_V);
    }
    progress(opt, r + 1, opt.runs);
  }
  std::vector<CaseAcc> accs{std::move(ca)};
  finish_cases(res, accs, opt);
  res.method = "spec-test";
  res.profile = tb.name;
  const auto mean_of = [&](const char* k) { return stat_of(res, 0, k, &Stat::mean); };
  const auto within = [&](const char* k, double lo, double hi) {
    const Metric* mt = res.cases[0].find(k);
    if (!mt || mt->values.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::size_t in = 0;
    for (double v : mt->values) in += (v >= lo && v <= hi) ? 1 : 0;
    return static_cast<double>(in) / static_cast<double>(mt->values.size());
  };
  const auto& az = tb.accelerometer.zero_V;
  const auto& as = tb.accelerometer.sensitivity_V_per_si;
  const auto& gs = tb.gyroscope.sensitivity_V_per_si;
  const double g = units::kStandardGravity, dps = units::dps_to_radps(1.0);
  res.summary = {
      {"acc_x_zero_ave_V", mean_of("acc_x_zero_ave_V")},
      {"acc_y_zero_ave_V", mean_of("acc_y_zero_ave_V")},
      {"acc_x_sensitivity_mV_per_g", mean_of("acc_x_sensitivity_mV_per_g")},
      {"gyro_null_V", mean_of("gyro_null_V")},
      {"gyro_sensitivity_mV_per_dps", mean_of("gyro_sensitivity_mV_per_dps")},
      {"st1_difference_V", mean_of("st1_difference_V")},
      {"st2_difference_V", mean_of("st2_difference_V")},
      {"fraction_zero_within_spec", within("acc_x_zero_ave_V", az.min, az.max)},
      {"fraction_acc_sensitivity_within_spec",
       within("acc_x_sensitivity_mV_per_g", units::V_to_mV(as.min * g), units::V_to_mV(as.max * g))},
      {"fraction_gyro_sensitivity_within_spec",
       within("gyro_sensitivity_mV_per_dps", units::V_to_mV(gs.min * dps), units::V_to_mV(gs.max * dps))},
  };
  res.notes.push_back("self-test responses are drawn from the datasheet ST1/ST2 figures (the simulator has no ST pin)");
  res.notes.push_back("tilt tests hold the board at +-90 deg pitch (X) or roll (Y), 100 samples each; board tilt off");
  return res;
}

}  // namespace

Result run_experiment(const std::string& name, const Options& opt) {
  if (opt.runs == 0) throw std::invalid_argument("experiment: runs must be >= 1");
  Result r;
  if (name == "stationary") r = stationary(opt);
  else if (name == "rotary") r = rotary(opt);
  else if (name == "track-1d") r = track_1d(opt);
  else if (name == "planar-2d") r = planar_2d(opt);
  else if (name == "bias-analysis") r = bias_analysis(opt);
  else if (name == "spec-tests") r = spec_tests(opt);
  else throw std::invalid_argument("experiment: unknown experiment '" + name + "'");
  r.runs = opt.runs;
  r.seed = opt.seed;
  return r;
}

}  // namespace memsnav::experiment
