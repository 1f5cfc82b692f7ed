#pragma once
// Saturation and shock: a clipped sample (ImuSample::acc_clipped / gyro_clipped) says only that the
// true value lies beyond the reading, by an unknown amount (heel strikes reach 5-10 g, well past a
// +-2 g part). memsnav does not trust it:
//  1. process-noise inflation: for every clipped axis, the error of the reading over the interval is
//     modelled as white noise of sigma SaturationConfig::acc_excess_sigma_mps2 / gyro_excess_sigma_radps,
//     so the filter's covariance grows by what the clipping may have hidden (velocity: R (s^2 dt^2) R',
//     attitude: R (s^2 dt^2) R', s per body axis);
//  2. no zero-velocity decision from a window that holds a clipped sample, or within hold_off_s after
//     one (the shock rings the sensor);
//  3. a record whose samples are (nearly) all clipped is bad input for the caller to reject.
// Pure functions the navigators call.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/ins.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav::saturation {

/// True when any present axis of the sample is clipped.
bool clipped(const ImuSample& s);

/// Extra process noise for the interval dt (s) after sample s, as variances added to P (SI squared):
/// per body axis, (acc_excess_sigma_mps2 * dt)^2 on velocity and (gyro_excess_sigma_radps * dt)^2 on
/// attitude for each clipped axis, zero otherwise.
struct Inflation {
  Eigen::Vector3d vel_var_b = Eigen::Vector3d::Zero();  ///< (m/s)^2 per body axis
  Eigen::Vector3d att_var_b = Eigen::Vector3d::Zero();  ///< rad^2 per body axis
  bool any() const { return (vel_var_b.array() > 0.0).any() || (att_var_b.array() > 0.0).any(); }
};
Inflation inflation(const ImuSample& s, double dt_s, const SaturationConfig& cfg);
/// P += blockdiag(vel: R_nb diag(vel_var_b) R_nb', att: R_nb diag(att_var_b) R_nb') in the 15-state
/// layout of ins.hpp (velocity and attitude errors are resolved in n).
void inflate(ins::ErrorCov& P, const Eigen::Quaterniond& q_nb, const Inflation& infl);

/// Tracks the last clipped sample so that stance decisions can be vetoed.
struct ClipGuard {
  std::int64_t last_clip_ns = std::numeric_limits<std::int64_t>::min();
  std::size_t clipped_samples = 0;
  std::size_t samples = 0;
};
/// Notes one sample (call for every sample, in order).
void note(ClipGuard& g, const ImuSample& s);
/// False when a clipped sample lies within window_s + hold_off_s before t_ns (s, ns): a zero-velocity
/// (or zero-angular-rate) update must not be applied at t_ns.
bool zupt_allowed(const ClipGuard& g, std::int64_t t_ns, double window_s, const SaturationConfig& cfg);
/// Any clipped sample in the window (the detector's samples).
bool window_clipped(std::span<const ImuSample> window);

/// Fraction (0..1) of samples with a clipped axis; the caller rejects a record above
/// SaturationConfig::max_clipped_fraction as bad input.
double clipped_fraction(std::span<const ImuSample> samples);

}  // namespace memsnav::nav::saturation
