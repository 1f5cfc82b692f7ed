#include "memsnav/nav/eskf.hpp"

#include <cmath>

namespace memsnav::nav::ins {

ErrorCov initial_covariance(const InitialSigmas& s) {
  ErrorVector d;
  const auto sq = [](double v) { return v * v; };
  d << Eigen::Vector3d::Constant(sq(s.position_m)), Eigen::Vector3d::Constant(sq(s.velocity_mps)),
      Eigen::Vector3d(sq(s.tilt_rad), sq(s.tilt_rad), sq(s.yaw_rad)), Eigen::Vector3d::Constant(sq(s.acc_bias_mps2)),
      Eigen::Vector3d::Constant(sq(s.gyro_bias_radps));
  return d.asDiagonal();
}

ErrorCov transition_matrix(const Eigen::Matrix3d& R_nb, const Eigen::Vector3d& f_n, double dt) {
  ErrorCov phi = ErrorCov::Identity();
  phi.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt;
  phi.block<3, 3>(kVel, kAtt) = -skew(f_n) * dt;
  phi.block<3, 3>(kVel, kAccBias) = -R_nb * dt;
  phi.block<3, 3>(kAtt, kGyroBias) = -R_nb * dt;
  return phi;
}

ErrorCov process_noise(const ImuNoise& n, double dt) {
  const auto sq = [](double v) { return v * v; };
  ErrorVector d;
  d << Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(sq(n.accelerometer_noise_density) * dt),
      Eigen::Vector3d::Constant(sq(n.gyroscope_noise_density) * dt),
      Eigen::Vector3d::Constant(sq(n.accelerometer_random_walk) * dt),
      Eigen::Vector3d::Constant(sq(n.gyroscope_random_walk) * dt);
  return d.asDiagonal();
}

void propagate_covariance(ErrorCov& P, const Eigen::Matrix3d& R_nb, const Eigen::Vector3d& f_n, double dt,
                          const ImuNoise& n) {
  // Phi = I + G, G's non-zero blocks (3 x 3; 0 p, 1 v, 2 theta, 3 ba, 4 bg) G01 = dt I, G12 = A,
  // G13 = B, G24 = B. First M = Phi P by row blocks, then the lower triangle of M Phi' by column
  // blocks (the result is symmetric), then the upper triangle mirrored: only the parts of M that the
  // lower triangle reads are formed, about 700 multiplications instead of the 900 of the two full
  // half-products, and none for the symmetrisation.
  const Eigen::Matrix3d A = -skew(f_n) * dt;
  const Eigen::Matrix3d B = -R_nb * dt;
  ErrorCov M = P;
  M.block<3, 6>(kPos, 0) += dt * P.block<3, 6>(kVel, 0);
  M.block<3, 12>(kVel, 0) += A * P.block<3, 12>(kAtt, 0) + B * P.block<3, 12>(kAccBias, 0);
  M.block<3, 15>(kAtt, 0) += B * P.block<3, 15>(kGyroBias, 0);
  P.block<15, 3>(0, kPos) = M.block<15, 3>(0, kPos) + dt * M.block<15, 3>(0, kVel);
  P.block<12, 3>(kVel, kVel) = M.block<12, 3>(kVel, kVel) + M.block<12, 3>(kVel, kAtt) * A.transpose() +
                               M.block<12, 3>(kVel, kAccBias) * B.transpose();
  P.block<9, 3>(kAtt, kAtt) = M.block<9, 3>(kAtt, kAtt) + M.block<9, 3>(kAtt, kGyroBias) * B.transpose();
  const auto sq = [](double v) { return v * v; };
  const double qv = sq(n.accelerometer_noise_density) * dt, qa = sq(n.gyroscope_noise_density) * dt;
  const double qba = sq(n.accelerometer_random_walk) * dt, qbg = sq(n.gyroscope_random_walk) * dt;
  for (int i = 0; i < 3; ++i) {
    P(kVel + i, kVel + i) += qv;
    P(kAtt + i, kAtt + i) += qa;
    P(kAccBias + i, kAccBias + i) += qba;
    P(kGyroBias + i, kGyroBias + i) += qbg;
  }
  for (int j = 1; j < kStates; ++j)
    for (int i = 0; i < j; ++i) P(i, j) = P(j, i);
}

Update zupt_update(const InsState& x, double sigma_mps) {
  Update u;
  u.m = 3;
  u.name = "zupt";
  u.r.head<3>() = -x.v_nb_n;
  u.H.block<3, 3>(0, kVel).setIdentity();
  u.R.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (sigma_mps * sigma_mps);
  return u;
}

Update zaru_update(const InsState& x, const Eigen::Vector3d& w_meas_b, double sigma_radps) {
  Update u;
  u.m = 3;
  u.name = "zaru";
  u.r.head<3>() = w_meas_b - x.b_g;
  u.H.block<3, 3>(0, kGyroBias).setIdentity();
  u.R.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (sigma_radps * sigma_radps);
  return u;
}

Update zupt_zaru_update(const InsState& x, const Eigen::Vector3d& w_meas_b, double sigma_mps, double sigma_radps) {
  Update u;
  u.m = 6;
  u.name = "zupt+zaru";
  u.r.head<3>() = -x.v_nb_n;
  u.r.segment<3>(3) = w_meas_b - x.b_g;
  u.H.block<3, 3>(0, kVel).setIdentity();
  u.H.block<3, 3>(3, kGyroBias).setIdentity();
  u.R.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * (sigma_mps * sigma_mps);
  u.R.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() * (sigma_radps * sigma_radps);
  return u;
}

void Eskf::initialize(const InsState& x) {
  x_ = x;
  inc_.reset();
}

bool Eskf::propagate(const ImuSample& s) {
  const auto inc = inc_.push(s, x_.b_a, x_.b_g);
  if (!inc) {
    x_.t_ns = s.t_ns;
    return false;
  }
  last_R_nb_ = x_.q_nb.toRotationMatrix();
  last_f_n_ = strapdown_step(x_, *inc, g_);
  last_dt_ = inc->dt;
  propagate_covariance(x_.P, last_R_nb_, last_f_n_, inc->dt, noise_);
  x_.t_ns = s.t_ns;
  return true;
}

}  // namespace memsnav::nav::ins
