// Levenberg-Marquardt with Marquardt's diagonal scaling and a simple lambda schedule (x10 / x0.1).
#include "memsnav/calib/lm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace memsnav::calib {

Eigen::MatrixXd numeric_jacobian(const ResidualFn& f, const Eigen::VectorXd& x, double relative_step) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd J;
  Eigen::VectorXd xp = x;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = std::max(relative_step * std::abs(x(j)), 1e-9);
    xp(j) = x(j) + h;
    const Eigen::VectorXd rp = f(xp);
    xp(j) = x(j) - h;
    const Eigen::VectorXd rm = f(xp);
    xp(j) = x(j);
    if (j == 0) J.resize(rp.size(), n);
    J.col(j) = (rp - rm) / (2.0 * h);
  }
  return J;
}

LmResult levenberg_marquardt(const ResidualFn& f, const Eigen::VectorXd& x0, const LmOptions& opt,
                             const JacobianFn& jacobian) {
  auto jac = [&](const Eigen::VectorXd& x) {
    return jacobian ? jacobian(x) : numeric_jacobian(f, x, opt.fd_relative_step);
  };
  LmResult res;
  res.x = x0;
  res.residual = f(x0);
  if (!res.residual.allFinite()) throw std::invalid_argument("levenberg_marquardt: residual not finite at x0");
  if (res.residual.size() < x0.size())
    throw std::invalid_argument("levenberg_marquardt: fewer residuals than parameters");
  res.cost = 0.5 * res.residual.squaredNorm();
  res.initial_cost = res.cost;
  double lambda = opt.initial_lambda;
  res.jacobian = jac(res.x);
  for (int it = 0; it < opt.max_iterations; ++it) {
    res.iterations = it + 1;
    const Eigen::MatrixXd JtJ = res.jacobian.transpose() * res.jacobian;
    const Eigen::VectorXd g = res.jacobian.transpose() * res.residual;
    Eigen::VectorXd d = JtJ.diagonal();
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = std::max(d(i), 1e-30);
    bool improved = false;
    for (int tries = 0; tries < 30; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * d;
      const Eigen::VectorXd dx = A.ldlt().solve(-g);
      if (!dx.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      const Eigen::VectorXd xn = res.x + dx;
      const Eigen::VectorXd rn = f(xn);
      const double cn = rn.allFinite() ? 0.5 * rn.squaredNorm() : std::numeric_limits<double>::infinity();
      if (cn < res.cost) {
        const double rel = (res.cost - cn) / std::max(res.cost, 1e-300);
        const bool small_step = dx.norm() <= opt.step_tolerance * (res.x.norm() + opt.step_tolerance);
        res.x = xn;
        res.residual = rn;
        res.cost = cn;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        res.jacobian = jac(res.x);
        if (rel < opt.cost_tolerance || small_step) {
          res.converged = true;
          return res;
        }
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) {  // no downhill step at any damping: at a minimum to working precision
      res.converged = true;
      return res;
    }
  }
  return res;
}

FitDiagnostics fit_diagnostics(const Eigen::MatrixXd& J, const Eigen::VectorXd& r) {
  FitDiagnostics d;
  const Eigen::Index m = J.rows();
  const Eigen::Index n = J.cols();
  Eigen::VectorXd colnorm(n);
  for (Eigen::Index j = 0; j < n; ++j) colnorm(j) = std::max(J.col(j).norm(), 1e-300);
  const Eigen::MatrixXd Js = J * colnorm.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeThinU | Eigen::ComputeThinV);
  d.singular_values = svd.singularValues();
  const double smax = d.singular_values.size() > 0 ? d.singular_values(0) : 0.0;
  d.rank = 0;
  for (Eigen::Index i = 0; i < d.singular_values.size(); ++i)
    if (d.singular_values(i) > 1e-10 * smax) ++d.rank;
  const double smin = d.singular_values.size() > 0 ? d.singular_values(d.singular_values.size() - 1) : 0.0;
  d.condition_number = smin > 0.0 ? smax / smin : std::numeric_limits<double>::infinity();
  const double dof = static_cast<double>(std::max<Eigen::Index>(m - n, 1));
  d.sigma = std::sqrt(r.squaredNorm() / dof);
  d.param_std = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  d.covariance = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
  if (d.rank == n) {
    // (J^T J)^-1 = D^-1 V S^-2 V^T D^-1 with J = U S V^T D (D = column norms).
    const Eigen::MatrixXd V = svd.matrixV();
    const Eigen::VectorXd s2inv = d.singular_values.array().square().inverse();
    const Eigen::MatrixXd cov_s = V * s2inv.asDiagonal() * V.transpose();
    d.covariance = colnorm.cwiseInverse().asDiagonal() * cov_s * colnorm.cwiseInverse().asDiagonal();
    d.covariance *= d.sigma * d.sigma;
    d.param_std = d.covariance.diagonal().cwiseSqrt();
  }
  return d;
}

}  // namespace memsnav::calib
