#pragma once
// A small Levenberg-Marquardt least-squares solver (Eigen only) and the fit diagnostics every
// calibration reports: singular values / condition number of the Jacobian, residual sigma and
// parameter standard deviations from (J^T J)^-1 sigma^2. Units are whatever the residual and
// parameters carry; the solver is unit-agnostic (columns are scaled internally, Marquardt style).
#include <Eigen/Core>
#include <functional>

namespace memsnav::calib {

/// r(x): residual vector for parameter vector x (fixed length for a given problem).
using ResidualFn = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
/// J(x) = d r / d x (rows = residuals, cols = parameters). Empty -> central differences.
using JacobianFn = std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>;

struct LmOptions {
  int max_iterations = 200;
  double step_tolerance = 1e-12;     ///< stop when |dx| <= tol * (|x| + tol)
  double cost_tolerance = 1e-15;     ///< stop when the relative cost decrease is below this
  double initial_lambda = 1e-3;      ///< damping relative to diag(J^T J)
  double fd_relative_step = 1e-6;    ///< central-difference step, relative to |x_i| (absolute floor 1e-9)
};

struct LmResult {
  Eigen::VectorXd x;          ///< solution
  Eigen::VectorXd residual;   ///< r(x)
  Eigen::MatrixXd jacobian;   ///< J(x)
  double cost = 0.0;          ///< 0.5 * |r|^2
  double initial_cost = 0.0;  ///< 0.5 * |r(x0)|^2
  int iterations = 0;
  bool converged = false;
};

/// Central-difference Jacobian of f at x.
Eigen::MatrixXd numeric_jacobian(const ResidualFn& f, const Eigen::VectorXd& x, double relative_step = 1e-6);

/// Minimise 0.5 |f(x)|^2 from x0. Throws std::invalid_argument when f returns non-finite values at x0
/// or fewer residuals than parameters.
LmResult levenberg_marquardt(const ResidualFn& f, const Eigen::VectorXd& x0, const LmOptions& options = {},
                             const JacobianFn& jacobian = {});

/// Conditioning and uncertainty of a least-squares fit at its solution.
struct FitDiagnostics {
  Eigen::VectorXd singular_values;  ///< of the column-scaled Jacobian, descending
  double condition_number = 0.0;    ///< s_max / s_min of the column-scaled Jacobian (inf when rank deficient)
  int rank = 0;                     ///< numerical rank (s_i > 1e-10 s_max)
  double sigma = 0.0;               ///< residual standard deviation sqrt(|r|^2 / (m - n)), residual units
  Eigen::VectorXd param_std;        ///< sqrt(diag((J^T J)^-1)) * sigma, parameter units (inf when rank deficient)
  Eigen::MatrixXd covariance;       ///< (J^T J)^-1 sigma^2
};

/// Diagnostics from the Jacobian J (m x n) and the residual r at the solution. Columns are scaled to
/// unit norm before the SVD so the condition number does not depend on parameter units.
FitDiagnostics fit_diagnostics(const Eigen::MatrixXd& J, const Eigen::VectorXd& r);

}  // namespace memsnav::calib
