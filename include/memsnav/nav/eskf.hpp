#pragma once
// The 15-state error-state Kalman filter (layout and update of nav/ins.hpp) around the strapdown of
// nav/strapdown.hpp.
//
// Error dynamics (continuous, errors as in ins.hpp; a_n = R_nb f_b the specific force in n):
//   dp' = dv
//   dv' = -[a_n x] dtheta - R_nb dba + R_nb n_a
//   dtheta' = -R_nb dbg + R_nb n_g
//   dba' = n_ba,  dbg' = n_bg
// Discrete over dt (first order, right at IMU rates): Phi = I + F dt, i.e. the blocks
//   Phi_pv = I dt, Phi_vtheta = -[a_n x] dt, Phi_vba = -R_nb dt, Phi_thetabg = -R_nb dt;
// Q_d = diag(0, s_a^2 dt I, s_g^2 dt I, s_ba^2 dt I, s_bg^2 dt I) with the ImuNoise densities
// (isotropic noise, so R n R' = n and Q_d stays diagonal). Phi P Phi' is formed block by block
// (Phi = I + G with G sparse), its lower triangle only, then mirrored: about 1/9 of the
// multiplications of the dense product.
//
// Still-period measurements (both through ins::apply_update):
//   ZUPT: z = 0 = v_nb_n,        r = -v_nb_n,          H = [0 I 0 0 0],  R = s_zupt^2 I
//   ZARU: z = w_meas = w + b_g,  r = w_meas - b_g_est,  H = [0 0 0 0 I],  R = s_zaru^2 I
// Together (6-D) they re-estimate the gyro bias directly and the accelerometer bias and tilt through
// the velocity coupling, in every still period.
#include <cstdint>

#include <Eigen/Core>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/ins.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/strapdown.hpp"

namespace memsnav::nav::ins {

/// Initial 1-sigma uncertainties of the error state.
struct InitialSigmas {
  double position_m = 1.0e-3;
  double velocity_mps = 1.0e-3;
  double tilt_rad = 5.0e-3;         ///< roll and pitch after the still-window alignment
  double yaw_rad = 1.0e-3;          ///< 0 by definition without a magnetometer (n x = initial forward)
  double acc_bias_mps2 = 0.05;
  double gyro_bias_radps = 1.0e-3;  ///< after the still-window mean
};

/// Initial covariance (diagonal) from the sigmas.
ErrorCov initial_covariance(const InitialSigmas& s);

/// Discrete transition matrix Phi (dense; for tests and the benchmark baseline).
ErrorCov transition_matrix(const Eigen::Matrix3d& R_nb, const Eigen::Vector3d& f_n, double dt);
/// Discrete process noise Q_d (diagonal) over dt, s.
ErrorCov process_noise(const ImuNoise& noise, double dt);
/// P <- Phi P Phi' + Q_d by blocks, exactly symmetric (the lower triangle mirrored). f_n: specific force in n over the interval, m/s^2.
void propagate_covariance(ErrorCov& P, const Eigen::Matrix3d& R_nb, const Eigen::Vector3d& f_n, double dt,
                          const ImuNoise& noise);

/// Zero-velocity update (3-D), sigma in m/s.
Update zupt_update(const InsState& x, double sigma_mps);
/// Zero-angular-rate update (3-D) from the measured rate w_meas_b (rad/s, bias not removed).
Update zaru_update(const InsState& x, const Eigen::Vector3d& w_meas_b, double sigma_radps);
/// Both in one 6-D update (one Joseph step instead of two).
Update zupt_zaru_update(const InsState& x, const Eigen::Vector3d& w_meas_b, double sigma_mps, double sigma_radps);

/// Strapdown + covariance propagation; updates through apply_update.
class Eskf {
 public:
  Eskf(const ImuNoise& noise, double gravity_mps2) : noise_(noise), g_(gravity_mps2) {}
  /// Start from x (its P is the initial covariance); the next sample only opens the first interval.
  void initialize(const InsState& x);
  /// One sample: strapdown over the interval since the previous one and covariance propagation.
  /// Returns false for the first sample after initialize (no interval yet).
  bool propagate(const ImuSample& s);
  /// ins::apply_update on the state; returns the NIS.
  double update(const Update& u) { return apply_update(x_, u); }
  const InsState& state() const { return x_; }
  InsState& state() { return x_; }
  const ImuNoise& noise() const { return noise_; }
  double gravity_mps2() const { return g_; }
  /// Phi of the last propagation (transition_matrix of its interval): for the smoother (nav/rts_smoother.hpp).
  ErrorCov last_transition() const { return transition_matrix(last_R_nb_, last_f_n_, last_dt_); }

 private:
  ImuNoise noise_;
  double g_;
  InsState x_;
  IncrementBuilder inc_;
  Eigen::Matrix3d last_R_nb_ = Eigen::Matrix3d::Identity();  // the last interval's R_nb, f_n (m/s^2), dt (s)
  Eigen::Vector3d last_f_n_ = Eigen::Vector3d::Zero();
  double last_dt_ = 0.0;
};

}  // namespace memsnav::nav::ins
