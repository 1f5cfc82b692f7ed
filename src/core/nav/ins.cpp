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

// Adds the error estimate dx to the nominal state and resets it (the convention of ins.hpp).
void inject(InsState& x, const ErrorVector& dx) {
  x.p_nb_n += dx.segment<3>(kPos);
  x.v_nb_n += dx.segment<3>(kVel);
  x.q_nb = (rotation_vector_to_quaternion(dx.segment<3>(kAtt)) * x.q_nb).normalized();
  x.b_a += dx.segment<3>(kAccBias);
  x.b_g += dx.segment<3>(kGyroBias);
}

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
  inject(x, dx);
  return nis_value;
}

// Row i of H is the unit vector of state idx[i] (ZUPT, ZARU, a position or velocity fix): fills idx and
// returns true, else false.
template <int M>
bool selection_rows(const Update& u, int (&idx)[M]) {
  for (int i = 0; i < M; ++i) {
    idx[i] = -1;
    for (int j = 0; j < kStates; ++j) {
      const double h = u.H(i, j);
      if (h == 0.0) continue;
      if (h != 1.0 || idx[i] >= 0) return false;
      idx[i] = j;
    }
    if (idx[i] < 0) return false;
    for (int k = 0; k < i; ++k)
      if (idx[k] == idx[i]) return false;
  }
  return true;
}

// The Joseph form when H selects states (selection_rows), the update of every still sample. With
// HP' = P H' (the rows idx of P, transposed), S = H P H' + R, K = HP' S^-1:
//   (I - K H) P (I - K H)' + K R K' = P - K HP - HP' K' + K S K' = P + E K' + (E K')',
//   E = K S / 2 - HP'.
// Algebraically the Joseph form for any gain K (nothing assumes K optimal; E K' + K E' is its deviation
// from P, E the residual of the gain equation K S = HP' halved minus HP'); symmetric by construction,
// so only the lower triangle is formed. About 2500 multiplications, all fixed-size (S^-1 from the
// Cholesky factor by substitution, no general triangular-solve dispatch).
template <int M>
double joseph_selection(InsState& x, const Update& u, const int (&idx)[M]) {
  using MatSF = Eigen::Matrix<double, kStates, M>;
  using MatFF = Eigen::Matrix<double, M, M>;
  using VecF = Eigen::Matrix<double, M, 1>;
  const ErrorCov& P = x.P;
  MatSF HPt;  // P H'
  for (int i = 0; i < M; ++i) HPt.col(i) = P.row(idx[i]).transpose();
  MatFF S;
  for (int k = 0; k < M; ++k)
    for (int i = 0; i < M; ++i) S(i, k) = HPt(idx[k], i) + u.R(i, k);
  const Eigen::LLT<MatFF> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("ins update: innovation covariance not positive definite");
  // S^-1 = L^-T L^-1 with L^-1 by forward substitution (column j of L^-1 solves L y = e_j).
  const MatFF L = llt.matrixL();
  MatFF Li = MatFF::Zero();
  for (int j = 0; j < M; ++j) {
    Li(j, j) = 1.0 / L(j, j);
    for (int i = j + 1; i < M; ++i) {
      double acc = 0.0;
      for (int k = j; k < i; ++k) acc += L(i, k) * Li(k, j);
      Li(i, j) = -acc / L(i, i);
    }
  }
  const MatFF Si = Li.transpose().lazyProduct(Li);
  const VecF r = u.r.template head<M>();
  const double nis_value = r.dot(Si * r);
  const MatSF K = HPt.lazyProduct(Si);
  const MatSF E = 0.5 * K.lazyProduct(S) - HPt;
  const ErrorCov F = E.lazyProduct(K.transpose());
  ErrorCov Pn;
  for (int j = 0; j < kStates; ++j)
    for (int i = j; i < kStates; ++i) {
      const double v = 0.5 * (P(i, j) + P(j, i)) + (F(i, j) + F(j, i));
      Pn(i, j) = v;
      Pn(j, i) = v;
    }
  const ErrorVector dx = K * r;
  x.P = Pn;
  inject(x, dx);
  return nis_value;
}

template <int M>
double joseph_dispatch(InsState& x, const Update& u) {
  int idx[M];
  return selection_rows<M>(u, idx) ? joseph_selection<M>(x, u, idx) : joseph_update<M>(x, u);
}

}  // namespace

double apply_update(InsState& x, const Update& u) {
  check_dim(u);
  switch (u.m) {
    case 1: return joseph_dispatch<1>(x, u);
    case 2: return joseph_dispatch<2>(x, u);
    case 3: return joseph_dispatch<3>(x, u);
    case 4: return joseph_dispatch<4>(x, u);
    case 5: return joseph_dispatch<5>(x, u);
    default: return joseph_dispatch<6>(x, u);
  }
}

}  // namespace memsnav::nav::ins
