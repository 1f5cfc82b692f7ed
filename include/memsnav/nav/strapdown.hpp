#pragma once
// 3-D strapdown mechanisation in the local level frame n (docs/conventions.md: origin at the start,
// x initial forward or north, z down; flat, non-rotating Earth, constant gravity g_n = (0, 0, +g) —
// right for a person walking a few hundred metres; the Earth rate, 7.3e-5 rad/s, is below the gyro
// bias of the MEMS parts this serves and is absorbed by the bias estimate).
//
// Each sample becomes an increment pair over dt = t_k - t_{k-1}:
//   from rates:       dtheta = (w_{k-1} + w_k)/2 dt,  dv = (f_{k-1} + f_k)/2 dt  (trapezoid)
//   from increments:  dtheta = ImuSample::dtheta_b,   dv = ImuSample::dv_b   (when the sample has them)
// biases removed (dtheta -= b_g dt, dv -= b_a dt), then the two-sample coning and sculling corrections
// with the previous increment (Savage 1998; exact to second order for a constant-rate coning motion):
//   alpha = dtheta + 1/12 dtheta_prev x dtheta
//   beta  = dv + 1/2 dtheta x dv + 1/12 (dtheta_prev x dv + dv_prev x dtheta)
// and the update
//   q_nb <- q_nb * q(alpha),   dv_n = R_nb(t_{k-1}) beta + g_n dt,
//   p_nb_n <- p_nb_n + v_nb_n dt + dv_n dt/2,   v_nb_n <- v_nb_n + dv_n.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/ins.hpp"

namespace memsnav::nav::ins {

/// One bias-corrected, coning/sculling-corrected increment pair over dt.
struct Increment {
  Eigen::Vector3d dtheta_b = Eigen::Vector3d::Zero();  ///< rad
  Eigen::Vector3d dv_b = Eigen::Vector3d::Zero();      ///< m/s (specific force, gravity not included)
  double dt = 0.0;                                     ///< s
};

/// Turns samples into increments: keeps the previous sample's rates and increments for the trapezoid
/// and the coning/sculling terms.
class IncrementBuilder {
 public:
  /// First sample: no interval yet (returns nullopt); afterwards the increment from the previous sample
  /// to s, biases b_a (m/s^2) and b_g (rad/s) removed. dt <= 0 throws std::invalid_argument.
  std::optional<Increment> push(const ImuSample& s, const Eigen::Vector3d& b_a, const Eigen::Vector3d& b_g);
  void reset() { have_prev_ = false; have_inc_ = false; }

 private:
  bool have_prev_ = false, have_inc_ = false;
  std::int64_t t_prev_ = 0;
  Eigen::Vector3d w_prev_ = Eigen::Vector3d::Zero(), f_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dth_prev_ = Eigen::Vector3d::Zero(), dv_prev_ = Eigen::Vector3d::Zero();
};

/// Gravity in n, z down: (0, 0, +g), m/s^2.
inline Eigen::Vector3d gravity_n(double g_mps2) { return {0.0, 0.0, g_mps2}; }

/// Advance the nominal state by one increment (equations above). Specific force of the interval in n
/// (R_nb beta / dt, m/s^2) returned for the error-state Jacobian.
Eigen::Vector3d strapdown_step(InsState& x, const Increment& inc, double g_mps2);

/// Heading (yaw) of q_nb, rad, clockwise positive about z down (ZYX Euler yaw), in (-pi, pi].
double yaw_of(const Eigen::Quaterniond& q_nb);
/// q_nb from roll, pitch, yaw (rad, ZYX: R_nb = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Quaterniond quaternion_from_euler(double roll, double pitch, double yaw);

/// Initial alignment from a still window.
struct Alignment {
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();
  double roll = 0.0, pitch = 0.0, yaw = 0.0;           ///< rad
  Eigen::Vector3d gyro_bias_b = Eigen::Vector3d::Zero();  ///< mean rate, rad/s
  Eigen::Vector3d f_mean_b = Eigen::Vector3d::Zero();     ///< mean specific force, m/s^2
  double gravity_measured_mps2 = 0.0;                  ///< |f_mean|
  bool heading_from_magnetometer = false;
  double rate_hz = 0.0;                                ///< from the window's timestamps
};

/// Accumulates the still window at the start: roll = atan2(-f_y, -f_z), pitch = atan2(f_x, sqrt(f_y^2 +
/// f_z^2)) of the mean specific force (at rest f_b = R_bn (0, 0, -g)); gyro bias = mean rate; heading
/// from the mean magnetic field levelled by roll and pitch, yaw = atan2(-m_y, m_x), when the samples
/// carry m_b, else `yaw0` (0: n x = initial forward).
class Aligner {
 public:
  explicit Aligner(double duration_s) : duration_s_(duration_s) {}
  /// Returns true when the window is complete (s is the last sample of it).
  bool push(const ImuSample& s);
  /// Throws std::invalid_argument when fewer than two samples were pushed or the mean force is ~0.
  Alignment result(double yaw0) const;
  std::size_t samples() const { return n_; }

 private:
  double duration_s_;
  std::size_t n_ = 0, n_mag_ = 0;
  std::int64_t t0_ = 0, t_last_ = 0;
  Eigen::Vector3d sum_f_ = Eigen::Vector3d::Zero(), sum_w_ = Eigen::Vector3d::Zero(),
                  sum_m_ = Eigen::Vector3d::Zero();
};

}  // namespace memsnav::nav::ins
