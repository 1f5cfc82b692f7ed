#include "memsnav/sim/error_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "memsnav/core/units.hpp"

namespace memsnav::sim {

namespace {

using Member = bool ErrorSwitches::*;
const std::array<std::pair<const char*, Member>, 17>& switch_table() {
  static const std::array<std::pair<const char*, Member>, 17> t{{
      {"white_noise", &ErrorSwitches::white_noise},
      {"output_filter", &ErrorSwitches::output_filter},
      {"unit_bias", &ErrorSwitches::unit_bias},
      {"unit_sensitivity", &ErrorSwitches::unit_sensitivity},
      {"bias_instability", &ErrorSwitches::bias_instability},
      {"random_walk", &ErrorSwitches::random_walk},
      {"nonlinearity", &ErrorSwitches::nonlinearity},
      {"cross_axis", &ErrorSwitches::cross_axis},
      {"supply_ripple", &ErrorSwitches::supply_ripple},
      {"temperature", &ErrorSwitches::temperature},
      {"gyro_g_sensitivity", &ErrorSwitches::gyro_g_sensitivity},
      {"board_tilt", &ErrorSwitches::board_tilt},
      {"adc_quantisation", &ErrorSwitches::adc_quantisation},
      {"adc_clipping", &ErrorSwitches::adc_clipping},
      {"timing_jitter", &ErrorSwitches::timing_jitter},
      {"timing_gaps", &ErrorSwitches::timing_gaps},
      {"noise_spikes", &ErrorSwitches::noise_spikes},
  }};
  return t;
}


/// Standard normal from the shared Engine (own polar method: portable across standard libraries).
double normal(Engine& eng) {
  for (;;) {
    const double u = static_cast<double>(static_cast<std::int64_t>(eng()) >> 11) * 0x1.0p-52;
    const double v = static_cast<double>(static_cast<std::int64_t>(eng()) >> 11) * 0x1.0p-52;
    const double r2 = u * u + v * v;
    if (r2 < 1.0 && r2 > 0.0) return u * std::sqrt(-2.0 * std::log(r2) / r2);
  }
}
double uniform_pm1(Engine& eng) { return static_cast<double>(static_cast<std::int64_t>(eng()) >> 11) * 0x1.0p-52; }

/// Normal(mean, sigma) truncated to [lo, hi] by rejection (clamped after many rejections).
double truncated(Engine& eng, double mean, double sigma, double lo, double hi) {
  if (!(sigma > 0.0)) return std::clamp(mean, lo, hi);
  for (int i = 0; i < 64; ++i) {
    const double x = mean + sigma * normal(eng);
    if (x >= lo && x <= hi) return x;
  }
  return std::clamp(mean, lo, hi);
}

/// A level with guaranteed limits (zero, sensitivity): truncated normal around the typical value with
/// sigma = (max - min) / 6 inside [min, max]; the nominal value when the limits are not both given.
double draw_level(const sensor::MinTypMax& m, Engine& eng) {
  const double nom = m.nominal();
  if (!(m.has_min() && m.has_max())) return nom;
  return truncated(eng, nom, (m.max - m.min) / 6.0, m.min, m.max);
}

/// A signed error term given as "+-" (typ = typical magnitude, max = limit): N(0, typ) truncated to
/// +-max; sigma = max/3 when only the limit is given; limit 3 sigma when only typ is given.
double draw_pm(const sensor::MinTypMax& m, Engine& eng) {
  double limit = m.has_max() ? m.max : sensor::kNaN;
  if (m.has_min() && m.has_max()) limit = std::max(std::fabs(m.min), std::fabs(m.max));
  double sigma = m.has_typ() ? std::fabs(m.typ) : (std::isnan(limit) ? 0.0 : limit / 3.0);
  if (std::isnan(limit)) limit = 3.0 * sigma;
  if (!(sigma > 0.0) || !(limit > 0.0)) return 0.0;
  return truncated(eng, 0.0, sigma, -limit, limit);
}
double draw_pm(double limit, Engine& eng) {
  if (!(limit > 0.0)) return 0.0;
  return truncated(eng, 0.0, limit / 3.0, -limit, limit);
}


/// Zero tempco limits (V/K) of a sensor: the tabulated tempco, else the worst-case drift over the
/// range divided by the largest distance from 25 degC (a linear drift must meet both ends).
sensor::MinTypMax zero_tempco(const sensor::AnalogSensorProfile& p) {
  if (p.zero_tempco_V_per_K.has_max() || p.zero_tempco_V_per_K.has_typ()) return p.zero_tempco_V_per_K;
  const sensor::MinTypMax& d = p.zero_drift_over_temp_V;
  if (!(d.has_max() || d.has_min()) || std::isnan(p.temp_min_K) || std::isnan(p.temp_max_K)) return {};
  const double span = std::max(p.temp_max_K - sensor::kDatasheetReferenceK, sensor::kDatasheetReferenceK - p.temp_min_K);
  const double lim = std::max(std::fabs(sensor::or_zero(d.min)), std::fabs(sensor::or_zero(d.max))) / span;
  return sensor::MinTypMax{-lim, sensor::kNaN, lim};
}

/// Sensitivity tempco (1/K): the fractional change ambient -> T_min/T_max over the same span.
sensor::MinTypMax sens_tempco(const sensor::AnalogSensorProfile& p) {
  const sensor::MinTypMax& f = p.sensitivity_tempco_frac;
  if (!(f.has_typ() || f.has_max()) || std::isnan(p.temp_min_K) || std::isnan(p.temp_max_K)) return {};
  const double span = std::max(p.temp_max_K - sensor::kDatasheetReferenceK, sensor::kDatasheetReferenceK - p.temp_min_K);
  sensor::MinTypMax out;
  out.typ = f.has_typ() ? f.typ / span : sensor::kNaN;
  if (f.has_max()) {
    out.max = f.max / span;
    out.min = f.has_min() ? f.min / span : -out.max;
  }
  return out;
}

ChannelDraw nominal_channel(const sensor::AnalogSensorProfile& p) {
  ChannelDraw c;
  c.zero_V = p.zero_V.nominal();
  c.sensitivity_V_per_si = p.sensitivity_V_per_si.nominal();
  c.range_si = sensor::or_zero(p.range_si);
  return c;
}

ChannelDraw draw_channel(const sensor::AnalogSensorProfile& p, const ErrorSwitches& sw, Engine& eng) {
  // Every figure is drawn, whether its switch is on or not, so that one switch does not shift the
  // random numbers of the others; the switch then selects drawn or nominal.
  ChannelDraw c = nominal_channel(p);
  const double zero = draw_level(p.zero_V, eng);
  const double sens = draw_level(p.sensitivity_V_per_si, eng);
  const double ztc = draw_pm(zero_tempco(p), eng);
  const double stc = draw_pm(sens_tempco(p), eng);
  const double nl_mag = std::fabs(draw_pm(p.nonlinearity_frac_fs, eng));
  const double nl = uniform_pm1(eng) < 0.0 ? -nl_mag : nl_mag;
  if (sw.unit_bias) c.zero_V = zero;
  if (sw.unit_sensitivity) c.sensitivity_V_per_si = sens;
  if (sw.temperature) {
    c.zero_tempco_V_per_K = ztc;
    c.sensitivity_tempco_per_K = stc;
  }
  if (sw.nonlinearity) c.nonlinearity_frac_fs = nl;
  return c;
}

}  // namespace

ErrorSwitches ErrorSwitches::all_on() {
  ErrorSwitches s;
  for (const auto& [name, m] : switch_table()) s.*m = true;
  return s;
}
ErrorSwitches ErrorSwitches::none() { return ErrorSwitches{}; }
ErrorSwitches ErrorSwitches::report_2007() {
  ErrorSwitches s = all_on();
  s.supply_ripple = false;
  s.nonlinearity = false;
  return s;
}

const std::vector<std::string>& ErrorSwitches::names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (const auto& [name, m] : switch_table()) v.emplace_back(name);
    return v;
  }();
  return n;
}

bool ErrorSwitches::set(const std::string& name, bool on) {
  for (const auto& [n, m] : switch_table())
    if (name == n) {
      this->*m = on;
      return true;
    }
  return false;
}

bool ErrorSwitches::get(const std::string& name) const {
  for (const auto& [n, m] : switch_table())
    if (name == n) return this->*m;
  throw std::invalid_argument("unknown error switch '" + name + "'");
}

double TemperatureModel::at(double t_s) const {
  const double tt = std::max(t_s, 0.0);
  double T = ambient_K + ambient_ramp_K_per_s * tt;
  if (warmup_tau_s > 0.0) T += warmup_rise_K * (1.0 - std::exp(-tt / warmup_tau_s));
  return T;
}

UnitDraw nominal_unit(const sensor::TestBedConfig& cfg) {
  UnitDraw u;
  u.acc_x = nominal_channel(cfg.accelerometer);
  u.acc_y = u.acc_x;
  u.gyro = nominal_channel(cfg.gyroscope);
  return u;
}

UnitDraw draw_unit(const sensor::TestBedConfig& cfg, const ErrorSwitches& sw, const ErrorParams& par,
                   Engine& eng) {
  UnitDraw u;
  u.acc_x = draw_channel(cfg.accelerometer, sw, eng);
  u.acc_y = draw_channel(cfg.accelerometer, sw, eng);
  u.gyro = draw_channel(cfg.gyroscope, sw, eng);
  const sensor::AnalogSensorProfile& a = cfg.accelerometer;
  const double cxy = draw_pm(a.cross_axis_frac, eng);
  const double cyx = draw_pm(a.cross_axis_frac, eng);
  const double mis = draw_pm(sensor::or_zero(a.alignment_error_rad), eng);
  const double ata = draw_pm(sensor::or_zero(a.axis_to_axis_alignment_rad), eng);
  if (sw.cross_axis) {
    u.cross_xy_frac = cxy;
    u.cross_yx_frac = cyx;
    u.misalign_rad = mis;
    u.axis_to_axis_rad = ata;
  }
  // Gyro linear-acceleration sensitivity: datasheet magnitude ("any axis"), direction random per unit.
  double d[3] = {normal(eng), normal(eng), normal(eng)};
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (sw.gyro_g_sensitivity && n > 0.0) {
    u.gyro_g_sens_si = sensor::or_zero(cfg.gyroscope.g_sensitivity_si_per_mps2);
    for (int i = 0; i < 3; ++i) u.gyro_g_dir[i] = d[i] / n;
  }
  const double roll = par.tilt_max_rad * uniform_pm1(eng);
  const double pitch = par.tilt_max_rad * uniform_pm1(eng);
  if (sw.board_tilt) {
    u.tilt_roll_rad = roll;
    u.tilt_pitch_rad = pitch;
  }
  return u;
}

double output_noise_sigma_V(double density_si_per_sqrt_hz, double sensitivity_V_per_si, double f_c_hz) {
  if (!(density_si_per_sqrt_hz >= 0.0) || !(f_c_hz > 0.0) || !std::isfinite(sensitivity_V_per_si))
    throw std::invalid_argument("output_noise_sigma_V: density >= 0, f_c > 0 and a finite sensitivity needed");
  return density_si_per_sqrt_hz * std::fabs(sensitivity_V_per_si) * std::sqrt(0.5 * units::kPi * f_c_hz);
}

}  // namespace memsnav::sim
