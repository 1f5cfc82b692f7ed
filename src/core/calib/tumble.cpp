#include "memsnav/calib/tumble.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "memsnav/core/error.hpp"

namespace memsnav::calib {

TumbleAxis tumble_axis(double vp, double vm, double v0, const std::string& source) {
  if (!std::isfinite(vp) || !std::isfinite(vm))
    throw InputError(source, 0, "", "tumble readings must be finite numbers");
  if (vp == vm)
    throw InputError(source, 0, "", "+1 g and -1 g readings are equal: the axis was not turned over (or is dead)");
  TumbleAxis a;
  a.scale_per_g = 0.5 * (vp - vm);
  a.bias = 0.5 * (vp + vm);
  a.zero_g_mismatch = std::isfinite(v0) ? v0 - a.bias : std::numeric_limits<double>::quiet_NaN();
  return a;
}

std::vector<TumbleAxis> tumble_axes(const std::vector<double>& vp, const std::vector<double>& vm,
                                    const std::string& source) {
  if (vp.size() != vm.size() || vp.empty() || vp.size() > 3)
    throw InputError(source, 0, "", "need 1-3 axes with one +1 g and one -1 g reading each");
  std::vector<TumbleAxis> out;
  for (std::size_t i = 0; i < vp.size(); ++i) out.push_back(tumble_axis(vp[i], vm[i], std::nan(""), source));
  return out;
}

SixPositionResult six_position_fit(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& f,
                                   const std::string& source) {
  const std::size_t n = v.size();
  if (f.size() != n) throw InputError(source, 0, "", "readings and applied-g orientations differ in count");
  if (n < 4)
    throw InputError(source, 0, "", "six-position fit needs at least 4 positions (6 recommended: each axis up and "
                                    "down), got " + std::to_string(n));
  // Unknowns per output axis j: row M_j (3) and b_j; design A = [f^T 1].
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n), 4);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    A.row(r) << f[i].transpose(), 1.0;
    Y.row(r) = v[i].transpose();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  SixPositionResult res;
  res.condition_number = s(3) > 0.0 ? s(0) / s(3) : std::numeric_limits<double>::infinity();
  if (!(s(3) > 1e-9 * s(0)))
    throw InputError(source, 0, "", "the applied-g orientations do not span 3-D plus offset (each axis must be seen "
                                    "both up and down, e.g. +x,-x,+y,-y,+z,-z): bias and scale are not separable");
  const Eigen::MatrixXd X = svd.solve(Y);  // 4 x 3
  res.M = X.topRows(3).transpose();
  res.bias = X.row(3).transpose();
  res.scale_per_g = res.M.diagonal();
  res.cross_axis = res.M;
  for (int j = 0; j < 3; ++j) res.cross_axis.row(j) /= res.M(j, j);
  res.cross_axis -= Eigen::Matrix3d::Identity();
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    res.residual.push_back(v[i] - (res.M * f[i] + res.bias));
    ss += res.residual.back().squaredNorm();
  }
  res.rms_residual = std::sqrt(ss / static_cast<double>(3 * n));
  return res;
}

}  // namespace memsnav::calib
