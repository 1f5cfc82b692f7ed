#include "memsnav/nav/ins.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace memsnav::nav::ins {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  // Below ~1e-8 rad the series is exact to double precision and avoids 0/0.
  if (angle < 1e-8) {
    Eigen::Quaterniond q(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    return q.normalized();
  }
  const Eigen::Vector3d axis = theta / angle;
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
}

namespace {

using MatM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMeas, kMaxMeas>;
using MatHM = Eigen::Matrix<double, Eigen::Dynamic, kStates, 0, kMaxMeas, kStates>;
using VecM = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeas, 1>;

void check_dim(const Update& u) {
  if (u.m < 1 || u.m > kMaxMeas) throw std::invalid_argument("ins update: dimension out of 1..6");
}

}  // namespace

double nis(const InsState& x, const Update& u) {
  check_dim(u);
  const MatHM H = u.H.topRows(u.m);
  const MatM S = H * x.P * H.transpose() + u.R.topLeftCorner(u.m, u.m);
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("ins update: innovation covariance not positive definite");
  const VecM r = u.r.head(u.m);
  return r.dot(llt.solve(r));
}

double apply_update(InsState& x, const Update& u) {
  check_dim(u);
  const MatHM H = u.H.topRows(u.m);
  const MatM R = u.R.topLeftCorner(u.m, u.m);
  const VecM r = u.r.head(u.m);
  const Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMaxMeas> PHt = x.P * H.transpose();
  const MatM S = H * PHt + R;
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("ins update: innovation covariance not positive definite");
  // K = P H' S^-1, from the Cholesky factor (S symmetric positive definite).
  const Eigen::Matrix<double, kStates, Eigen::Dynamic, 0, kStates, kMaxMeas> K =
      llt.solve(PHt.transpose()).transpose();
  const double nis_value = r.dot(llt.solve(r));
  const ErrorVector dx = K * r;
  // Joseph form: stays symmetric positive semi-definite under rounding, unlike (I - K H) P.
  const ErrorCov IKH = ErrorCov::Identity() - K * H;
  ErrorCov P = IKH * x.P * IKH.transpose() + K * R * K.transpose();
  x.P = 0.5 * (P + P.transpose());

  x.p_nb_n += dx.segment<3>(kPos);
  x.v_nb_n += dx.segment<3>(kVel);
  x.q_nb = (rotation_vector_to_quaternion(dx.segment<3>(kAtt)) * x.q_nb).normalized();
  x.b_a += dx.segment<3>(kAccBias);
  x.b_g += dx.segment<3>(kGyroBias);
  return nis_value;
}

}  // namespace memsnav::nav::ins
