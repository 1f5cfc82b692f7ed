#include "memsnav/nav/redundant.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace memsnav::nav::redundant {

namespace {

constexpr std::size_t kMaxUnits = 32;

double median_of(std::vector<double> v) {
  const std::size_t n = v.size();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double hi = *mid;
  if (n % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), mid);
  return 0.5 * (lo + hi);
}

// Fuses one axis of every unit whose reading is not clipped; indexes in `rejected` are unit indexes.
Fused fuse_axis(std::span<const double> values, std::span<const bool> clipped, Fusion method, double tol) {
  std::vector<double> good;
  std::vector<std::size_t> idx;
  std::uint32_t clipped_mask = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (clipped[i]) {
      clipped_mask |= 1U << i;
    } else {
      good.push_back(values[i]);
      idx.push_back(i);
    }
  }
  if (good.empty()) {  // every unit clipped: the median of the clipped readings, flagged by the caller
    Fused f = median_fused(values, 0.0);
    f.rejected = 0;
    return f;
  }
  const Fused g = method == Fusion::vote ? vote(good, tol) : median_fused(good, tol);
  Fused out = g;
  out.rejected = clipped_mask;
  for (std::size_t k = 0; k < idx.size(); ++k)
    if ((g.rejected >> k) & 1U) out.rejected |= 1U << idx[k];
  return out;
}

}  // namespace

std::string_view to_string(Fusion f) { return f == Fusion::median ? "median" : "vote"; }

Fusion parse_fusion(std::string_view name) {
  if (name == "median") return Fusion::median;
  if (name == "vote") return Fusion::vote;
  throw std::invalid_argument("redundant fusion '" + std::string(name) + "': expected median or vote");
}

double median(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("median of no values");
  return median_of(std::vector<double>(values.begin(), values.end()));
}

Fused median_fused(std::span<const double> values, double tolerance) {
  if (values.size() > kMaxUnits) throw std::invalid_argument("redundant fusion: more than 32 readings");
  Fused f;
  f.value = median(values);
  f.used = values.size();
  if (tolerance > 0.0)
    for (std::size_t i = 0; i < values.size(); ++i)
      if (std::abs(values[i] - f.value) > tolerance) f.rejected |= 1U << i;
  return f;
}

Fused vote(std::span<const double> values, double tolerance) {
  if (values.empty()) throw std::invalid_argument("vote of no values");
  if (values.size() > kMaxUnits) throw std::invalid_argument("redundant fusion: more than 32 readings");
  if (!(tolerance >= 0.0)) throw std::invalid_argument("vote: tolerance must be >= 0");
  const std::size_t n = values.size();
  // The reading with the most others within tolerance is the centre of the largest agreeing group
  // (O(N^2), N is a handful of units). Ties: the group with the smaller spread around its centre.
  std::size_t best = 0, best_count = 0;
  double best_spread = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t count = 0;
    double spread = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double d = std::abs(values[j] - values[i]);
      if (d <= tolerance) {
        ++count;
        spread += d;
      }
    }
    if (count > best_count || (count == best_count && spread < best_spread)) {
      best = i;
      best_count = count;
      best_spread = spread;
    }
  }
  Fused f;
  if (2 * best_count <= n) {  // no strict majority: fall back on the median, flag nothing
    f.value = median(values);
    f.used = n;
    f.majority = false;
    return f;
  }
  double sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (std::abs(values[j] - values[best]) <= tolerance) {
      sum += values[j];
      ++f.used;
    } else {
      f.rejected |= 1U << j;
    }
  }
  f.value = sum / static_cast<double>(f.used);
  return f;
}

ImuSample fuse(std::span<const ImuSample> units, const RedundantConfig& cfg, FusionStats* stats) {
  if (units.empty()) throw std::invalid_argument("redundant fusion: no units");
  if (units.size() > kMaxUnits) throw std::invalid_argument("redundant fusion: more than 32 units");
  ImuSample out = units[0];
  out.dtheta_b.reset();
  out.dv_b.reset();
  out.acc_counts.setConstant(std::numeric_limits<double>::quiet_NaN());
  out.gyro_counts.setConstant(std::numeric_limits<double>::quiet_NaN());
  AxisMask present = 0xFF;
  for (const auto& u : units) {
    if (u.t_ns != units[0].t_ns) throw std::invalid_argument("redundant fusion: units sampled at different times");
    present &= u.present;
  }
  out.present = present;
  const std::size_t n = units.size();
  std::vector<double> values(n);
  if (stats != nullptr) ++stats->samples;
  for (std::size_t axis = 0; axis < 6; ++axis) {
    const bool acc = axis < 3;
    const auto k = static_cast<Eigen::Index>(axis % 3);
    bool all_clipped = true;
    std::array<bool, kMaxUnits> clipped{};
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = acc ? units[i].f_ib_b(k) : units[i].w_ib_b(k);
      clipped[i] = acc ? units[i].acc_clipped[axis % 3] : units[i].gyro_clipped[axis % 3];
      all_clipped = all_clipped && clipped[i];
    }
    const Fused f = fuse_axis(values, std::span<const bool>(clipped.data(), n), cfg.method,
                              acc ? cfg.acc_tolerance_mps2 : cfg.gyro_tolerance_radps);
    if (acc) {
      out.f_ib_b(k) = f.value;
      out.acc_clipped[axis % 3] = all_clipped;
    } else {
      out.w_ib_b(k) = f.value;
      out.gyro_clipped[axis % 3] = all_clipped;
    }
    if (stats != nullptr) {
      stats->rejected[axis] += static_cast<std::size_t>(std::popcount(f.rejected));
      if (!f.majority) ++stats->no_majority[axis];
    }
  }
  return out;
}

BiquadCoefficients butterworth_lowpass(double cutoff_hz, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || !(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 * rate_hz))
    throw std::invalid_argument("butterworth low-pass: need 0 < cutoff < rate / 2");
  // Bilinear transform s = 2 fs (1 - z^-1) / (1 + z^-1) with the analogue cutoff pre-warped to
  // K = tan(pi fc / fs); H(s) = 1 / (s^2 + s / Q + 1), Q = 1 / sqrt(2).
  const double K = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double q_inv = std::numbers::sqrt2;
  const double norm = 1.0 / (1.0 + K * q_inv + K * K);
  BiquadCoefficients c;
  c.b0 = K * K * norm;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (K * K - 1.0) * norm;
  c.a2 = (1.0 - K * q_inv + K * K) * norm;
  return c;
}

double gain(const BiquadCoefficients& c, double f_hz, double rate_hz) {
  const double w = 2.0 * std::numbers::pi * f_hz / rate_hz;
  // H(e^jw) = (b0 + b1 e^-jw + b2 e^-2jw) / (1 + a1 e^-jw + a2 e^-2jw).
  const double nr = c.b0 + c.b1 * std::cos(w) + c.b2 * std::cos(2.0 * w);
  const double ni = -(c.b1 * std::sin(w) + c.b2 * std::sin(2.0 * w));
  const double dr = 1.0 + c.a1 * std::cos(w) + c.a2 * std::cos(2.0 * w);
  const double di = -(c.a1 * std::sin(w) + c.a2 * std::sin(2.0 * w));
  return std::hypot(nr, ni) / std::hypot(dr, di);
}

double Biquad::step(double x) {
  if (!primed_) {
    // Steady state for a constant input x: y = x (unity DC gain), and the transposed direct form
    // II states s1 = y - b0 x, s2 = b2 x - a2 y.
    s2_ = c_.b2 * x - c_.a2 * x;
    s1_ = c_.b1 * x - c_.a1 * x + s2_;
    primed_ = true;
  }
  const double y = c_.b0 * x + s1_;
  s1_ = c_.b1 * x - c_.a1 * y + s2_;
  s2_ = c_.b2 * x - c_.a2 * y;
  return y;
}

ImuLowPass::ImuLowPass(double cutoff_hz, double rate_hz)
    : f_{Biquad(butterworth_lowpass(cutoff_hz, rate_hz)), Biquad(butterworth_lowpass(cutoff_hz, rate_hz)),
         Biquad(butterworth_lowpass(cutoff_hz, rate_hz)), Biquad(butterworth_lowpass(cutoff_hz, rate_hz)),
         Biquad(butterworth_lowpass(cutoff_hz, rate_hz)), Biquad(butterworth_lowpass(cutoff_hz, rate_hz))} {}

ImuSample ImuLowPass::step(const ImuSample& s) {
  ImuSample out = s;
  for (Eigen::Index k = 0; k < 3; ++k) {
    out.f_ib_b(k) = f_[static_cast<std::size_t>(k)].step(s.f_ib_b(k));
    out.w_ib_b(k) = f_[static_cast<std::size_t>(k) + 3].step(s.w_ib_b(k));
  }
  // Increments no longer match the filtered rates.
  out.dtheta_b.reset();
  out.dv_b.reset();
  return out;
}

}  // namespace memsnav::nav::redundant
