// Closed-form and exact-discrete error growth of free integration (see the header for the derivation).
#include "memsnav/theory/error_growth.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <stdexcept>

namespace memsnav::theory {
namespace {

void check_component(const NoiseComponent& c) {
  if (!std::isfinite(c.sigma_si) || c.sigma_si < 0.0 || !(c.rho >= 0.0) || !(c.rho < 1.0))
    throw std::invalid_argument("theory: noise component needs finite sigma >= 0 and 0 <= rho < 1");
}

// Var(sum_i w_i x_i) for x the sum of independent AR(1) components: for each, sigma^2 * (sum w_i^2 +
// 2 sum_i w_i S_i) with S_i = sum_{j<i} w_j rho^{i-j} (one pass, S_i = rho (S_{i-1} + w_{i-1})).
double weighted_variance(const std::vector<double>& w, const std::vector<NoiseComponent>& noise) {
  double var = 0.0;
  for (const auto& c : noise) {
    if (c.sigma_si == 0.0) continue;
    double sq = 0.0, cross = 0.0, S = 0.0, w_prev = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (i > 0) S = c.rho * (S + w_prev);
      sq += w[i] * w[i];
      cross += w[i] * S;
      w_prev = w[i];
    }
    var += c.sigma_si * c.sigma_si * (sq + 2.0 * cross);
  }
  return var;
}

void check_plan(const LegacyPlan& p) {
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) throw std::invalid_argument("theory: dt must be > 0");
  if (p.data_points < 1) throw std::invalid_argument("theory: data_points must be >= 1");
}

// Weights over [calibration window][gap][data] for the error after k intervals. kernel(k, j) is the
// weight of data sample j < k; the bias estimate subtracts sum(kernel) / M from each window sample.
template <class Kernel>
std::vector<double> legacy_sigma(const std::vector<NoiseComponent>& noise, const LegacyPlan& plan,
                                 std::size_t gap, Kernel kernel) {
  check_plan(plan);
  for (const auto& c : noise) check_component(c);
  const std::size_t M = plan.cal_points;
  const std::size_t lead = M > 0 ? M + gap : 0;
  const std::size_t intervals = plan.data_points - 1;
  std::vector<double> out(intervals + 1, 0.0);
  std::vector<double> w(lead + intervals, 0.0);
  for (std::size_t k = 1; k <= intervals; ++k) {
    double sum = 0.0;
    for (std::size_t j = 0; j < intervals; ++j) {
      const double v = j < k ? kernel(k, j) : 0.0;
      w[lead + j] = v;
      sum += v;
    }
    for (std::size_t i = 0; i < M; ++i) w[i] = -sum / static_cast<double>(M);
    for (std::size_t i = M; i < lead; ++i) w[i] = 0.0;
    out[k] = std::sqrt(weighted_variance(w, noise));
  }
  return out;
}

}  // namespace

NoiseComponent rc_filtered(double density, double bandwidth_hz, double dt_s) {
  if (!(density >= 0.0) || !std::isfinite(density) || !(dt_s > 0.0))
    throw std::invalid_argument("rc_filtered: density must be >= 0 and dt > 0");
  if (!(bandwidth_hz > 0.0) || !std::isfinite(bandwidth_hz))
    return NoiseComponent{std::numeric_limits<double>::infinity(), 0.0};
  const double sigma = density * std::sqrt(0.5 * std::numbers::pi * bandwidth_hz);
  return NoiseComponent{sigma, std::exp(-2.0 * std::numbers::pi * bandwidth_hz * dt_s)};
}

NoiseComponent white(double sigma_si) { return NoiseComponent{sigma_si, 0.0}; }

NoiseComponent gauss_markov(double sigma_si, double tau_s, double dt_s) {
  if (!(tau_s > 0.0) || !(dt_s > 0.0)) throw std::invalid_argument("gauss_markov: tau and dt must be > 0");
  return NoiseComponent{sigma_si, std::exp(-dt_s / tau_s)};
}

double quantisation_sigma(double step_si) { return step_si / std::sqrt(12.0); }

double random_walk_coefficient(const NoiseComponent& c, double dt_s) {
  check_component(c);
  return c.sigma_si * std::sqrt(dt_s * (1.0 + c.rho) / (1.0 - c.rho));
}

double position_sigma_white(double N, double T_s) { return N * std::pow(T_s, 1.5) / std::sqrt(3.0); }
double position_from_bias(double b, double T_s) { return 0.5 * b * T_s * T_s; }
double heading_sigma_white(double N, double T_s) { return N * std::sqrt(T_s); }
double heading_from_bias(double b, double T_s) { return b * T_s; }

std::vector<double> legacy_position_sigma(const std::vector<NoiseComponent>& noise, const LegacyPlan& plan) {
  const double dt2 = plan.dt_s * plan.dt_s;
  return legacy_sigma(noise, plan, 0, [dt2](std::size_t k, std::size_t j) {
    return dt2 * (static_cast<double>(k - j) - 0.5);
  });
}

std::vector<double> legacy_heading_sigma(const std::vector<NoiseComponent>& noise, const LegacyPlan& plan) {
  const double dt = plan.dt_s;
  return legacy_sigma(noise, plan, plan.cal_points, [dt](std::size_t, std::size_t) { return dt; });
}

std::vector<double> legacy_position_bias(double b, const LegacyPlan& plan) {
  check_plan(plan);
  std::vector<double> out(plan.data_points, 0.0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double T = plan.dt_s * static_cast<double>(k);
    out[k] = 0.5 * b * T * T;
  }
  return out;
}

std::vector<double> legacy_heading_bias(double b, const LegacyPlan& plan) {
  check_plan(plan);
  std::vector<double> out(plan.data_points, 0.0);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = b * plan.dt_s * static_cast<double>(k);
  return out;
}

namespace {
ChannelTheory channel(const sensor::AnalogSensorProfile& p, double C_F, const sensor::AdcConfig& adc,
                      double dt_s, const char* what) {
  ChannelTheory c;
  c.density_si_per_sqrt_hz = p.noise_density_si_per_sqrt_hz;
  const double sens = p.sensitivity_V_per_si.nominal();
  if (std::isnan(c.density_si_per_sqrt_hz) || std::isnan(sens) || sens == 0.0 || std::isnan(C_F))
    throw std::invalid_argument(std::string("theory_from_testbed: ") + what +
                                " needs noise density, sensitivity and capacitor");
  c.bandwidth_hz = p.bandwidth_hz(C_F);
  c.lsb_si = adc.volts_per_count() / std::abs(sens);
  c.sampled = rc_filtered(c.density_si_per_sqrt_hz, c.bandwidth_hz, dt_s);
  c.N_si_sqrt_s = random_walk_coefficient(c.sampled, dt_s);
  c.N_continuous_si_sqrt_s = c.density_si_per_sqrt_hz / std::sqrt(2.0);
  return c;
}
}  // namespace

TestBedTheory theory_from_testbed(const sensor::TestBedConfig& tb) {
  if (!(tb.sample_interval_s > 0.0)) throw std::invalid_argument("theory_from_testbed: sample interval must be > 0");
  TestBedTheory t;
  t.dt_s = tb.sample_interval_s;
  t.accel = channel(tb.accelerometer, tb.accel_C_F, tb.adc, t.dt_s, "accelerometer");
  t.gyro = channel(tb.gyroscope, tb.gyro_C_F, tb.adc, t.dt_s, "gyroscope");
  return t;
}

}  // namespace memsnav::theory
