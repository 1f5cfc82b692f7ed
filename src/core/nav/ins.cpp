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

namespace {

// The Joseph form for a fixed dimension M, with the products arranged for the few states an update
// touches (H has a handful of non-zero columns: ZUPT 3, ZUPT+ZARU 6, a position fix 6):
//   HP = H P (sum over H's non-zero columns j of H(:,j) P(j,:)),  S = HP H' + R,  K' = S^-1 HP,
//   A = (I - K H) P = P - K HP,   (I - K H) P (I - K H)' + K R K' = A + (K R - A H') K'.
// Algebraically the Joseph form (no use of K being optimal), about 4000 multiplications instead of the
// 8000 of the two dense 15x15 products, and fixed-size (no general matrix-product dispatch).
template <int M>
double joseph_update(InsState& x, const Update& u) {
  using MatFS = Eigen::Matrix<double, M, kStates>;
  using MatSF = Eigen::Matrix<double, kStates, M>;
  using MatFF = Eigen::Matrix<double, M, M>;
  using VecF = Eigen::Matrix<double, M, 1>;
  const MatFS H = u.H.template topRows<M>();
  const MatFF R = u.R.template topLeftCorner<M, M>();
  const VecF r = u.r.template head<M>();
  int cols[kStates];
  int nc = 0;
  for (int j = 0; j < kStates; ++j)
    if (!H.col(j).isZero(0.0)) cols[nc++] = j;
  MatFS HP = MatFS::Zero();
  for (int c = 0; c < nc; ++c) HP.noalias() += H.col(cols[c]) * x.P.row(cols[c]);
  MatFF S = R;
  for (int c = 0; c < nc; ++c) S.noalias() += HP.col(cols[c]) * H.col(cols[c]).transpose();
  const Eigen::LLT<MatFF> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("ins update: innovation covariance not positive definite");
  const MatSF K = llt.solve(HP).transpose();
  const double nis_value = r.dot(llt.solve(r));
  const ErrorVector dx = K * r;
  const ErrorCov A = x.P - K.lazyProduct(HP);
  MatSF B = K.lazyProduct(R);
  for (int c = 0; c < nc; ++c) B.noalias() -= A.col(cols[c]) * H.col(cols[c]).transpose();
  ErrorCov P = A + B.lazyProduct(K.transpose());
  x.P = 0.5 * (P + P.transpose());

  x.p_nb_n += dx.segment<3>(kPos);
  x.v_nb_n += dx.segment<3>(kVel);
  x.q_nb = (rotation_vector_to_quaternion(dx.segment<3>(kAtt)) * x.q_nb).normalized();
  x.b_a += dx.segment<3>(kAccBias);
  x.b_g += dx.segment<3>(kGyroBias);
  return nis_value;
}

}  // namespace

double apply_update(InsState& x, const Update& u) {
  check_dim(u);
  switch (u.m) {
    case 1: return joseph_update<1>(x, u);
    case 2: return joseph_update<2>(x, u);
    case 3: return joseph_update<3>(x, u);
    case 4: return joseph_update<4>(x, u);
    case 5: return joseph_update<5>(x, u);
    default: return joseph_update<6>(x, u);
  }
}

}  // namespace memsnav::nav::ins
