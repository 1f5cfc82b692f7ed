#include "memsnav/nav/saturation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace memsnav::nav::saturation {

namespace {

constexpr std::array<Axis, 3> kAcc{kAccX, kAccY, kAccZ};
constexpr std::array<Axis, 3> kGyro{kGyroX, kGyroY, kGyroZ};

// A sample whose mask says nothing (hand-built in tests) is taken to carry every axis.
bool carries(const ImuSample& s, Axis a) { return s.present == 0 || s.has(a); }

}  // namespace

bool clipped(const ImuSample& s) {
  for (std::size_t k = 0; k < 3; ++k)
    if ((s.acc_clipped[k] && carries(s, kAcc[k])) || (s.gyro_clipped[k] && carries(s, kGyro[k]))) return true;
  return false;
}

Inflation inflation(const ImuSample& s, double dt_s, const SaturationConfig& cfg) {
  Inflation out;
  if (!(dt_s > 0.0)) return out;
  const double v = cfg.acc_excess_sigma_mps2 * dt_s;
  const double a = cfg.gyro_excess_sigma_radps * dt_s;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    if (s.acc_clipped[k] && carries(s, kAcc[k])) out.vel_var_b(i) = v * v;
    if (s.gyro_clipped[k] && carries(s, kGyro[k])) out.att_var_b(i) = a * a;
  }
  return out;
}

void inflate(ins::ErrorCov& P, const Eigen::Quaterniond& q_nb, const Inflation& infl) {
  if (!infl.any()) return;
  const Eigen::Matrix3d R = q_nb.toRotationMatrix();
  P.block<3, 3>(ins::kVel, ins::kVel) += R * infl.vel_var_b.asDiagonal() * R.transpose();
  P.block<3, 3>(ins::kAtt, ins::kAtt) += R * infl.att_var_b.asDiagonal() * R.transpose();
}

void note(ClipGuard& g, const ImuSample& s) {
  ++g.samples;
  if (clipped(s)) {
    ++g.clipped_samples;
    g.last_clip_ns = s.t_ns;
  }
}

bool zupt_allowed(const ClipGuard& g, std::int64_t t_ns, double window_s, const SaturationConfig& cfg) {
  if (g.clipped_samples == 0) return true;
  const double since_s = static_cast<double>(t_ns - g.last_clip_ns) * 1e-9;
  return since_s > std::max(0.0, window_s) + std::max(0.0, cfg.hold_off_s);
}

bool window_clipped(std::span<const ImuSample> window) {
  for (const auto& s : window)
    if (clipped(s)) return true;
  return false;
}

double clipped_fraction(std::span<const ImuSample> samples) {
  if (samples.empty()) return 0.0;
  std::size_t n = 0;
  for (const auto& s : samples)
    if (clipped(s)) ++n;
  return static_cast<double>(n) / static_cast<double>(samples.size());
}

}  // namespace memsnav::nav::saturation
