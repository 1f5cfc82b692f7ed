#include "memsnav/legacy/pipeline.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::legacy {

void Params::validate() const {
  if (adc_bits < 1 || adc_bits > 31) throw std::invalid_argument("adc_bits must be 1..31, got " + std::to_string(adc_bits));
  if (!(vref_V > 0.0) || !std::isfinite(vref_V)) throw std::invalid_argument("vref_V must be finite and > 0");
  for (const double sf : {acc_x_sf_V_per_g, acc_y_sf_V_per_g, gyro_sf_V_per_dps})
    if (!std::isfinite(sf) || sf == 0.0) throw std::invalid_argument("sensitivities must be finite and non-zero");
  if (!(threshold_mps2 >= 0.0) || !std::isfinite(threshold_mps2))
    throw std::invalid_argument("threshold_mps2 must be finite and >= 0");
}

Integrator::Integrator(const Params& params, const Bias& bias) : p_(params), b_(bias) {
  p_.validate();
  if (!std::isfinite(b_.acc_x_V) || !std::isfinite(b_.acc_y_V) || !std::isfinite(b_.gyro_V))
    throw std::invalid_argument("bias must be finite");
  v_per_count_ = p_.volts_per_count();
}

SampleValues Integrator::convert(double acc_x_counts, double acc_y_counts, double gyro_counts) const {
  SampleValues s;
  // Step 3: counts -> volts, minus the bias (report: counts * .0048876 - cal).
  s.acc_x_cal_V = acc_x_counts * v_per_count_ - b_.acc_x_V;
  s.acc_y_cal_V = acc_y_counts * v_per_count_ - b_.acc_y_V;
  s.gyro_cal_V = gyro_counts * v_per_count_ - b_.gyro_V;
  // Step 4: volts -> SI; the report's noise threshold replaces small accelerations by 0.
  s.acc_x_mps2 = s.acc_x_cal_V / p_.acc_x_sf_V_per_g * units::kStandardGravity;
  s.acc_y_mps2 = s.acc_y_cal_V / p_.acc_y_sf_V_per_g * units::kStandardGravity;
  if (std::fabs(s.acc_x_mps2) < p_.threshold_mps2) s.acc_x_mps2 = 0.0;
  if (std::fabs(s.acc_y_mps2) < p_.threshold_mps2) s.acc_y_mps2 = 0.0;
  s.rate_dps = s.gyro_cal_V / p_.gyro_sf_V_per_dps;
  return s;
}

bool Integrator::push(std::int64_t t_ns, double acc_x_counts, double acc_y_counts, double gyro_counts) {
  prev_ = cur_;
  cur_ = convert(acc_x_counts, acc_y_counts, gyro_counts);
  if (n_ == 0) {
    t_prev_ns_ = t_ns;
    n_ = 1;
    return false;
  }
  if (t_ns <= t_prev_ns_)
    throw std::invalid_argument("sample " + std::to_string(n_) + ": time does not increase (" +
                                std::to_string(t_ns) + " ns after " + std::to_string(t_prev_ns_) + " ns)");
  // Interval n_-1 uses dt = t[i+1] - t[i] and the values of sample i (prev_).
  const double dt = dt_seconds(t_prev_ns_, t_ns);
  IntervalValues& v = iv_;
  v.dt_s = dt;
  // Step 4: constant acceleration over the interval: dx = v0 dt + a dt^2 / 2, then v += a dt.
  v.dx_m = v.vx_mps * dt + 0.5 * prev_.acc_x_mps2 * dt * dt;
  v.dy_m = v.vy_mps * dt + 0.5 * prev_.acc_y_mps2 * dt * dt;
  v.vx_mps += prev_.acc_x_mps2 * dt;
  v.vy_mps += prev_.acc_y_mps2 * dt;
  v.G_deg += prev_.rate_dps * dt;
  // Step 5: the body-frame displacement (P, theta) turned by the accumulated rotation G.
  v.theta_rad = std::atan2(v.dy_m, v.dx_m);  // quadrant-correct (report 5.2.7)
  v.phi_rad = v.theta_rad + units::deg_to_rad(v.G_deg);
  v.P_m = std::sqrt(v.dx_m * v.dx_m + v.dy_m * v.dy_m);
  v.X_m += v.P_m * std::cos(v.phi_rad);
  v.Y_m += v.P_m * std::sin(v.phi_rad);
  t_prev_ns_ = t_ns;
  ++n_;
  return true;
}

Result process(const Params& params, const Bias& bias, std::span<const std::int64_t> t_ns,
               std::span<const double> acc_x_counts, std::span<const double> acc_y_counts,
               std::span<const double> gyro_counts) {
  const std::size_t n = t_ns.size();
  if (acc_x_counts.size() != n || acc_y_counts.size() != n || gyro_counts.size() != n)
    throw std::invalid_argument("process: channels have different lengths");
  Integrator in(params, bias);
  for (std::size_t i = 0; i < n; ++i) in.push(t_ns[i], acc_x_counts[i], acc_y_counts[i], gyro_counts[i]);
  return in.result();
}

BiasAccumulator::BiasAccumulator(const Params& params) {
  params.validate();
  v_per_count_ = params.volts_per_count();
}

void BiasAccumulator::push(double acc_x_counts, double acc_y_counts, double gyro_counts) {
  sx_ += acc_x_counts;
  sy_ += acc_y_counts;
  sg_ += gyro_counts;
  ++n_;
}

Bias BiasAccumulator::bias() const {
  if (n_ == 0) throw std::invalid_argument("bias: no samples");
  const double n = static_cast<double>(n_);
  // Mean of counts times volts per count equals the mean of the volts (linear), one rounding fewer.
  return Bias{sx_ / n * v_per_count_, sy_ / n * v_per_count_, sg_ / n * v_per_count_};
}

Bias bias_from_first(std::size_t n, const Params& params, std::span<const double> acc_x_counts,
                     std::span<const double> acc_y_counts, std::span<const double> gyro_counts) {
  if (n == 0) throw std::invalid_argument("bias_from_first: n must be >= 1");
  if (acc_x_counts.size() < n || acc_y_counts.size() < n || gyro_counts.size() < n)
    throw std::invalid_argument("bias_from_first: fewer than " + std::to_string(n) + " samples");
  BiasAccumulator acc(params);
  for (std::size_t i = 0; i < n; ++i) acc.push(acc_x_counts[i], acc_y_counts[i], gyro_counts[i]);
  return acc.bias();
}

}  // namespace memsnav::legacy
