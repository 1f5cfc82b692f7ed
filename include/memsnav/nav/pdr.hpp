#pragma once
// Step-and-heading dead reckoning ("pdr") for a body-worn unit: the report's planar hardware (2-axis
// accelerometer + yaw gyro) or a 3-D hand-held or waist-worn IMU. Frames per docs/conventions.md.
//
// Step detection: the signal m (3-D: |f| over the three accelerometer axes; planar: the forward force
// f_x, which surges once per step on a unit worn with x forward; |f_xy| would peak twice) minus its
// running mean (first-order low-pass, kMeanTau_s) is a = m - mean(m).
// A step is counted at a local maximum of a above NavConfig::pdr.peak_mps2, at least
// pdr.min_step_s after the previous step, and only after a has gone below zero since then (one
// count per oscillation).
// Step length (Weinberg 2002, Analog Devices AN-602): L = k (a_max - a_min)^(1/4) with a_max and a_min
// the extremes of a over the step, k = NavConfig::pdr.weinberg_k in m / (m/s^2)^(1/4); k is calibrated
// from one walk of known length by calibrate_weinberg_k. On the planar unit the range is that of the
// forward force, not the vertical one Weinberg used: the calibrated k absorbs the difference.
// Heading: the yaw rate is the angular rate about the gravity direction, w . d_b with d_b = -f_lp/|f_lp|
// (f_lp: specific force low-passed with kMeanTau_s; level unit: d_b = (0, 0, 1), the yaw rate is w_z);
// the planar unit uses w_z. The yaw rate is integrated (trapezoid) minus the bias b_g; b_g is
// re-estimated at every still period (scalar Kalman filter on the rate at rest, noise of
// NavConfig::noise), and the heading is held (not integrated) while still.
// Stillness: still_start/still_end events, recalibrate() (until the detector sees motion), or the
// zero-velocity detector (nav/zero_velocity.hpp, NavConfig::detector on the axes present).
// Each step moves the position by L along the heading; velocity = L / step interval along it.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/zero_velocity.hpp"

namespace memsnav::nav {

/// Weinberg step length, m: k (m/(m/s^2)^(1/4)) * (a_max - a_min)^(1/4), accelerations in m/s^2.
/// A non-positive range gives 0.
double weinberg_step_length(double k, double a_max_mps2, double a_min_mps2);

/// k from one walk of known length: distance_m / sum over the steps of (range_i)^(1/4), with range_i
/// = a_max - a_min of step i (m/s^2). Throws std::invalid_argument when distance_m <= 0 or not finite,
/// or when no step has a positive range.
double calibrate_weinberg_k(double distance_m, const std::vector<double>& step_ranges_mps2);

/// One detected step.
struct Step {
  std::int64_t t_ns = 0;     ///< time of the peak
  double a_max_mps2 = 0.0;   ///< extremes of the step signal over the step, m/s^2
  double a_min_mps2 = 0.0;
  double length_m = 0.0;     ///< Weinberg length with the configured k
  double psi_nb = 0.0;       ///< heading at the step, rad
};

class PdrNavigator final : public Navigator {
 public:
  explicit PdrNavigator(const NavConfig& config);
  std::string_view name() const override { return "pdr"; }
  /// The planar unit's axes are the minimum (acc x/y, gyro z); with acc z and gyro x/y present the
  /// 3-D path (gravity-projected yaw rate, |f| step signal) is used.
  AxisMask required_axes() const override { return kPlanarAxes; }
  void reset(const NavInit& init) override;
  void push(const ImuSample& s) override;
  NavState state() const override;
  void still_start(std::int64_t t_ns) override;
  void still_end(std::int64_t t_ns) override;
  /// Starts a still period now: the gyro bias is re-estimated until the detector sees motion.
  bool recalibrate() override;
  std::optional<std::size_t> steps() const override { return steps_.size(); }

  /// Every step so far (for calibrate_weinberg_k: a_max - a_min of each).
  const std::vector<Step>& step_list() const { return steps_; }
  /// Yaw gyro bias estimate, rad/s.
  double gyro_bias_radps() const { return b_g_; }

  /// Time constant of the running means (step-signal mean, gravity direction), s.
  static constexpr double kMeanTau_s = 1.0;

 private:
  void detect_step(const ImuSample& s, double dt);
  double yaw_rate(const ImuSample& s) const;

  NavConfig cfg_;
  NavState st_;
  std::optional<ZeroVelocityDetector> det_;
  std::vector<Step> steps_;
  bool three_d_ = false;
  bool signalled_ = false, button_ = false;
  Eigen::Vector3d f_lp_ = Eigen::Vector3d::Zero();  // low-passed specific force, m/s^2
  double m_mean_ = 0.0;                             // running mean of the step signal, m/s^2
  double a_max_ = 0.0, a_min_ = 0.0;                // extremes since the last step, m/s^2
  double a_prev_ = 0.0, a_prev2_ = 0.0;             // last two values of a, m/s^2
  bool armed_ = true;                               // a went below zero since the last step
  double w_prev_ = 0.0;                             // yaw rate of the previous sample, rad/s
  double b_g_ = 0.0, p_bg_ = 0.0;                   // yaw bias and its variance, rad/s, (rad/s)^2
  std::int64_t last_step_ns_ = 0;
};

}  // namespace memsnav::nav
