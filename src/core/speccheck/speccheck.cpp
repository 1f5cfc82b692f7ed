#include "memsnav/speccheck/speccheck.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::speccheck {
namespace {

using sensor::AnalogSensorProfile;
using sensor::MinTypMax;

MinTypMax scaled(const MinTypMax& m, double k) { return MinTypMax{m.min * k, m.typ * k, m.max * k}; }

double rss(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return kNaN;
  return std::sqrt(a * a + b * b);
}

std::string num(double v, int prec = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

// Ratiometric parts (ADXL203) scale zero and sensitivity with the supply.
double ratio(const AnalogSensorProfile& p, double supply_V) {
  return p.ratiometric && p.supply_nominal_V > 0.0 ? supply_V / p.supply_nominal_V : 1.0;
}

const AnalogSensorProfile& need(const AnalogSensorProfile* p, const char* what) {
  if (!p) throw std::invalid_argument(std::string("speccheck: measurements need the ") + what + " profile");
  return *p;
}

// mV per (deg/s) from V per (rad/s).
double mV_per_dps(double V_per_radps) { return units::V_to_mV(V_per_radps * units::dps_to_radps(1.0)); }

void finish(CheckLine& l, double tol = 1e-9) {
  l.verdict = judge_within(l.measured, l.limits, tol);
  if (l.verdict != Verdict::info && straddles(l.measured, l.confidence, l.limits)) {
    if (!l.note.empty()) l.note += "; ";
    l.note += "marginal: the 95 % interval reaches past a limit";
  }
}

void add_zero_g(std::vector<CheckLine>& out, const ZeroGMeasurement& z, const AnalogSensorProfile& a, double vs) {
  CheckLine l;
  l.test = "zero-g bias";
  l.device = z.device;
  l.axis = z.axis;
  l.condition = "0 g";
  l.measured = z.mean_V;
  l.confidence = z.conf_V;
  l.unit = "V";
  const double r = ratio(a, vs);
  l.limits = scaled(a.zero_V, r);
  l.rule = "mean within the 0 g voltage limits (" + a.name + " datasheet)";
  if (r != 1.0) l.rule += ", scaled ratiometrically to Vs = " + num(vs, 2) + " V";
  if (!std::isnan(z.min_V) && !std::isnan(z.max_V)) {
    l.note = "samples " + num(z.min_V) + ".." + num(z.max_V) + " V";
    if (!a.zero_V.within(z.min_V * 1.0 / r) || !a.zero_V.within(z.max_V / r)) l.note += " (extremes outside the limits)";
  }
  if (z.samples > 0) l.note += (l.note.empty() ? "" : ", ") + std::string("n = ") + std::to_string(z.samples);
  l.source = z.source;
  finish(l);
  out.push_back(std::move(l));
}

void add_one_g(std::vector<CheckLine>& out, const OneGMeasurement& m, const AnalogSensorProfile& a, double vs) {
  const double r = ratio(a, vs);
  int o = m.orientation;
  std::string onote;
  if (o == 0) {
    o = (m.plus_g_V >= m.minus_g_V) ? 1 : -1;
    if (o < 0) onote = "axis reversed: +1 g reads below 0 g (orientation -1 from sign(V+g - V-g))";
  } else if (o < 0) {
    onote = "axis reversed: orientation -1 as given";
  }
  const MinTypMax sens_mV = scaled(a.sensitivity_V_per_si, units::V_to_mV(units::kStandardGravity) * r);
  const double od = static_cast<double>(o);
  // 6.7.3's rule, per reading: each of +-1 g sits one sensitivity away from the 0 g reading.
  for (int s : {-1, +1}) {
    CheckLine l;
    l.test = "sensitivity, per point (6.7.3)";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = s > 0 ? "+1 g" : "-1 g";
    const double v = s > 0 ? m.plus_g_V : m.minus_g_V;
    const double c = s > 0 ? m.plus_conf_V : m.minus_conf_V;
    l.measured = units::V_to_mV(od * static_cast<double>(s) * (v - m.zero_g_V));
    l.confidence = units::V_to_mV(rss(c, m.zero_conf_V));
    l.unit = "mV";
    l.limits = sens_mV;
    l.rule = std::string(s > 0 ? "" : "-") + "o(V(" + l.condition + ") - V(0 g)) within 1 g x sensitivity limits (1 V +- 40 mV)";
    const double dev = l.measured - sens_mV.nominal();
    l.note = num(v, 3) + " - " + num(m.zero_g_V, 3) + " V; " + num(std::fabs(dev) < 0.5 ? 0.0 : dev, 0) + " mV from typ";
    if (!onote.empty()) l.note += "; " + onote;
    l.source = m.source;
    finish(l, 1e-6);
    out.push_back(std::move(l));
  }
  {
    CheckLine l;
    l.test = "sensitivity, scale factor (5.2.1)";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = "+-1 g";
    l.measured = units::V_to_mV(od * (m.plus_g_V - m.minus_g_V) / 2.0);
    l.confidence = units::V_to_mV(rss(m.plus_conf_V, m.minus_conf_V) / 2.0);
    l.unit = "mV/g";
    l.limits = sens_mV;
    l.rule = "SF = (V+g - V-g)/2 within sensitivity limits";
    if (!onote.empty()) l.note = onote;
    l.source = m.source;
    finish(l, 1e-6);
    out.push_back(std::move(l));
  }
  {
    CheckLine l;
    l.test = "bias from +-1 g (5.2.1)";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = "+-1 g";
    l.measured = (m.plus_g_V + m.minus_g_V) / 2.0;
    l.confidence = rss(m.plus_conf_V, m.minus_conf_V) / 2.0;
    l.unit = "V";
    l.limits = scaled(a.zero_V, r);
    l.rule = "B = (V+g + V-g)/2 within the 0 g voltage limits";
    l.source = m.source;
    finish(l);
    out.push_back(std::move(l));
  }
}

void add_gyro_null(std::vector<CheckLine>& out, const GyroNullMeasurement& n, const AnalogSensorProfile& g) {
  const double typ = g.zero_V.nominal();
  {
    CheckLine l;
    l.test = "gyro null";
    l.device = n.device;
    l.axis = "Z";
    l.condition = "0 deg/s";
    l.measured = n.null_V;
    l.confidence = n.conf_V;
    l.unit = "V";
    l.limits = g.zero_V;
    l.rule = (g.zero_V.has_min() || g.zero_V.has_max()) ? "within the initial null limits"
                                                        : "datasheet gives typ only (no guaranteed limits): reported";
    l.note = "deviation from typ " + num(units::V_to_mV(n.null_V - typ), 1) + " mV";
    l.source = n.source;
    finish(l);
    out.push_back(std::move(l));
  }
  const double env = std::max(std::fabs(g.zero_drift_over_temp_V.min), std::fabs(g.zero_drift_over_temp_V.max));
  if (!g.zero_V.has_min() && !g.zero_V.has_max() && !std::isnan(env) && !std::isnan(typ)) {
    CheckLine l;
    l.test = "gyro null envelope";
    l.device = n.device;
    l.axis = "Z";
    l.condition = "0 deg/s";
    l.measured = n.null_V;
    l.confidence = n.conf_V;
    l.unit = "V";
    l.limits = MinTypMax{typ - env, typ, typ + env};
    l.rule = "plausibility bound, not a guarantee: typ +- the worst-case null drift over temperature (" +
             num(units::V_to_mV(env), 0) + " mV)";
    l.source = n.source;
    finish(l);
    out.push_back(std::move(l));
  }
  const double R_out = g.filter_R_ohm.nominal();
  if (!std::isnan(R_out) && std::fabs(n.null_V - typ) > 1e-3) {
    // 6.7.4: R_NULL = (2.5 V x 180 kOhm) / (V_NULL0 - V_NULL1) brings the null to typ.
    CheckLine l;
    l.test = "null-adjust resistor (6.7.4)";
    l.device = n.device;
    l.axis = "Z";
    l.condition = "to " + num(typ, 2) + " V";
    l.measured = 2.5 * R_out / std::fabs(n.null_V - typ) * 1e-6;
    l.unit = "MOhm";
    l.rule = "R_NULL = 2.5 V x R_OUT / |V_null - typ|, to " + std::string(n.null_V > typ ? "V+" : "ground");
    l.source = n.source;
    l.verdict = Verdict::info;
    out.push_back(std::move(l));
  }
}

void add_gyro_rate(std::vector<CheckLine>& out, const GyroRateMeasurement& m, const AnalogSensorProfile& g) {
  if (!(std::fabs(m.rate_dps) > 0.0)) throw std::invalid_argument("speccheck: rate-table rate must be non-zero");
  CheckLine l;
  l.test = "gyro sensitivity (rate table)";
  l.device = m.device;
  l.axis = "Z";
  l.condition = num(m.rate_dps, 3) + " deg/s";
  l.measured = units::V_to_mV((m.rate_V - m.null_V) / m.rate_dps);
  l.confidence = units::V_to_mV(rss(m.rate_conf_V, m.null_conf_V) / std::fabs(m.rate_dps));
  l.unit = "mV/(deg/s)";
  l.limits = scaled(g.sensitivity_V_per_si, mV_per_dps(1.0));
  l.rule = "(V(rate) - V(null)) / rate within the initial sensitivity limits (clockwise positive)";
  l.note = num(m.rate_V, 6) + " - " + num(m.null_V, 6) + " V";
  l.source = m.source;
  finish(l, 1e-6);
  out.push_back(std::move(l));
}

void add_self_test(std::vector<CheckLine>& out, const SelfTestMeasurement& m, const AnalogSensorProfile& p,
                   double vs) {
  const auto it = std::find_if(p.self_tests.begin(), p.self_tests.end(),
                               [&](const sensor::SelfTest& st) { return st.pin == m.pin; });
  if (it == p.self_tests.end())
    throw std::invalid_argument("speccheck: profile " + p.name + " has no self-test pin '" + m.pin + "'");
  CheckLine l;
  l.test = "self-test response";
  l.device = m.device;
  l.axis = m.axis;
  l.condition = m.pin + " 0 -> 1";
  l.measured = units::V_to_mV(m.high_V - m.low_V);
  l.confidence = units::V_to_mV(rss(m.high_conf_V, m.low_conf_V));
  l.unit = "mV";
  // ADXL203 footnote 7: the self-test response changes cubically with Vs.
  const double r = ratio(p, vs);
  l.limits = scaled(it->response_V, units::V_to_mV(1.0) * r * r * r);
  l.rule = "output change within the self-test limits";
  if (r != 1.0) l.rule += " (scaled by (Vs/5 V)^3)";
  l.note = num(m.low_V, 3) + " V -> " + num(m.high_V, 3) + " V";
  l.source = m.source;
  finish(l, 1e-6);
  out.push_back(std::move(l));
}

void add_noise(std::vector<CheckLine>& out, const NoiseMeasurement& m, const AnalogSensorProfile& p) {
  const bool acc = m.kind == sensor::SensorKind::accelerometer;
  const double k = acc ? units::mps2_to_ug(1.0) : units::radps_to_dps(1.0);
  CheckLine l;
  l.test = "noise density";
  l.device = m.device;
  l.axis = m.axis;
  l.condition = num(m.f1_hz, 3) + ".." + num(m.f2_hz, 3) + " Hz";
  l.measured = m.density_si * k;
  l.confidence = m.conf_si * k;
  l.unit = acc ? "ug/sqrt(Hz)" : "deg/s/sqrt(Hz)";
  const double typ = p.noise_density_si_per_sqrt_hz * k;
  l.limits.typ = typ;
  const auto& on = p.output_noise_V_rms;
  if (on.has_typ() && on.has_max() && on.typ > 0.0) {
    // The density is given as typ only; the same datasheet's output noise max/typ ratio bounds it.
    l.limits.max = typ * on.max / on.typ;
    l.rule = "<= typ x (output noise max/typ = " + num(on.max / on.typ, 1) + ")";
  } else {
    l.rule = "datasheet gives typ only: reported (ratio to typ in note)";
  }
  l.note = "ratio to typ " + num(l.measured / typ, 2);
  if (!m.note.empty()) l.note += "; " + m.note;
  l.source = m.source;
  finish(l);
  out.push_back(std::move(l));
}

void add_tempco(std::vector<CheckLine>& out, const TempcoMeasurement& m, const AnalogSensorProfile& p) {
  const std::string span = num(units::K_to_degC(m.T_lo_K), 1) + ".." + num(units::K_to_degC(m.T_hi_K), 1) + " degC";
  if (m.kind == sensor::SensorKind::accelerometer) {
    // V/K -> mg/degC through the typical sensitivity, the conversion the datasheet's mg figure implies.
    const double sens = p.sensitivity_V_per_si.nominal();
    const double k = units::mps2_to_mg(1.0) / sens;
    CheckLine l;
    l.test = "zero-g tempco";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = span;
    l.measured = m.slope_V_per_K * k;
    l.confidence = m.conf_V_per_K * k;
    l.unit = "mg/degC";
    l.limits = scaled(p.zero_tempco_V_per_K, k);
    l.rule = "slope of a line fit, output vs temperature, within the 0 g offset-vs-temperature limits";
    l.source = m.source;
    finish(l);
    out.push_back(std::move(l));
    return;
  }
  {
    CheckLine l;
    l.test = "gyro null tempco";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = span;
    l.measured = units::V_to_mV(m.slope_V_per_K);
    l.confidence = units::V_to_mV(m.conf_V_per_K);
    l.unit = "mV/degC";
    l.rule = "no slope in the datasheet: reported";
    l.source = m.source;
    l.verdict = Verdict::info;
    out.push_back(std::move(l));
  }
  const double env = std::max(std::fabs(p.zero_drift_over_temp_V.min), std::fabs(p.zero_drift_over_temp_V.max));
  if (!std::isnan(env) && !std::isnan(p.temp_min_K) && !std::isnan(p.temp_max_K)) {
    const double T25 = units::degC_to_K(25.0);
    const double dT = std::max(T25 - p.temp_min_K, p.temp_max_K - T25);
    CheckLine l;
    l.test = "gyro null drift at T extremes";
    l.device = m.device;
    l.axis = m.axis;
    l.condition = "+-" + num(dT, 0) + " K from 25 degC";
    l.measured = units::V_to_mV(std::fabs(m.slope_V_per_K) * dT);
    l.confidence = units::V_to_mV(m.conf_V_per_K * dT);
    l.unit = "mV";
    l.limits = MinTypMax{0.0, kNaN, units::V_to_mV(env)};
    l.rule = "|slope| x largest distance to T_min/T_max within the null drift over temperature";
    l.note = "linear extrapolation from " + span;
    l.source = m.source;
    finish(l);
    out.push_back(std::move(l));
  }
}

}  // namespace

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::pass: return "PASS";
    case Verdict::fail: return "FAIL";
    case Verdict::info: return "INFO";
  }
  return "?";
}

Verdict judge_within(double value, const MinTypMax& limits, double tol) {
  if (!limits.has_min() && !limits.has_max()) return Verdict::info;
  if (!std::isfinite(value)) return Verdict::fail;
  double lo = limits.min, hi = limits.max;
  if (limits.has_min() && limits.has_max() && lo > hi) std::swap(lo, hi);
  const bool ok = (std::isnan(lo) || value >= lo - tol) && (std::isnan(hi) || value <= hi + tol);
  return ok ? Verdict::pass : Verdict::fail;
}

bool straddles(double value, double confidence, const MinTypMax& limits) {
  if (std::isnan(confidence) || std::isnan(value)) return false;
  double lo = limits.min, hi = limits.max;
  if (limits.has_min() && limits.has_max() && lo > hi) std::swap(lo, hi);
  const bool lo_in = std::isnan(lo) || value - confidence >= lo;
  const bool hi_in = std::isnan(hi) || value + confidence <= hi;
  const bool lo_out = !std::isnan(lo) && value + confidence < lo;
  const bool hi_out = !std::isnan(hi) && value - confidence > hi;
  return !(lo_in && hi_in) && !lo_out && !hi_out;
}

std::vector<CheckLine> evaluate(const SpecMeasurements& m, const AnalogSensorProfile* accel,
                                const AnalogSensorProfile* gyro) {
  if (!(m.supply_V > 0.0)) throw std::invalid_argument("speccheck: supply voltage must be > 0");
  std::vector<CheckLine> out;
  for (const auto& z : m.zero_g) add_zero_g(out, z, need(accel, "accelerometer"), m.supply_V);
  for (const auto& o : m.one_g) add_one_g(out, o, need(accel, "accelerometer"), m.supply_V);
  for (const auto& n : m.gyro_null) add_gyro_null(out, n, need(gyro, "gyroscope"));
  for (const auto& r : m.gyro_rate) add_gyro_rate(out, r, need(gyro, "gyroscope"));
  for (const auto& s : m.self_test) {
    const bool acc = s.kind == sensor::SensorKind::accelerometer;
    add_self_test(out, s, acc ? need(accel, "accelerometer") : need(gyro, "gyroscope"), m.supply_V);
  }
  for (const auto& n : m.noise) {
    const bool acc = n.kind == sensor::SensorKind::accelerometer;
    add_noise(out, n, acc ? need(accel, "accelerometer") : need(gyro, "gyroscope"));
  }
  for (const auto& t : m.tempco) {
    const bool acc = t.kind == sensor::SensorKind::accelerometer;
    add_tempco(out, t, acc ? need(accel, "accelerometer") : need(gyro, "gyroscope"));
  }
  return out;
}

Summary summarize(const std::vector<CheckLine>& lines) {
  Summary s;
  for (const auto& l : lines) {
    if (l.verdict == Verdict::pass) ++s.pass;
    else if (l.verdict == Verdict::fail) ++s.fail;
    else ++s.info;
  }
  return s;
}

MeanEstimate mean_estimate(std::span<const double> x) {
  MeanEstimate e;
  e.n = x.size();
  if (x.empty()) return e;
  double sum = 0.0;
  e.min = x[0];
  e.max = x[0];
  for (double v : x) {
    sum += v;
    e.min = std::min(e.min, v);
    e.max = std::max(e.max, v);
  }
  const double n = static_cast<double>(x.size());
  e.mean = sum / n;
  if (x.size() < 2) return e;
  double ss = 0.0, lag = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - e.mean;
    ss += d * d;
    if (i > 0) lag += d * (x[i - 1] - e.mean);
  }
  e.stddev = std::sqrt(ss / (n - 1.0));
  const double rho = ss > 0.0 ? std::clamp(lag / ss, 0.0, 0.99) : 0.0;
  e.n_eff = std::max(1.0, n * (1.0 - rho) / (1.0 + rho));
  e.half_width_95 = 1.96 * e.stddev / std::sqrt(e.n_eff);
  return e;
}

LineFit fit_line(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in length");
  LineFit f;
  f.n = x.size();
  if (x.size() < 3) throw std::invalid_argument("fit_line: need at least 3 points");
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("fit_line: x does not vary");
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double sse = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = y[i] - f.intercept - f.slope * x[i];
    sse += e * e;
  }
  f.slope_half_width_95 = 1.96 * std::sqrt(sse / (n - 2.0) / sxx);
  return f;
}

}  // namespace memsnav::speccheck
