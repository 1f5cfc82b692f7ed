#include "memsnav/calib/multi_position.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "memsnav/core/error.hpp"

namespace memsnav::calib {

Eigen::VectorXd acc_params(const TriadModel& m) {
  Eigen::VectorXd p(9);
  p << -m.T(0, 1), m.T(0, 2), -m.T(1, 2), m.K, m.b;
  return p;
}

TriadModel acc_model(const Eigen::VectorXd& p) {
  TriadModel m;
  m.T << 1.0, -p(0), p(1), 0.0, 1.0, -p(2), 0.0, 0.0, 1.0;
  m.K = p.segment<3>(3);
  m.b = p.segment<3>(6);
  return m;
}

Eigen::VectorXd gyro_params(const TriadModel& m) {
  Eigen::VectorXd p(9);
  p << -m.T(0, 1), m.T(0, 2), m.T(1, 0), -m.T(1, 2), -m.T(2, 0), m.T(2, 1), m.K;
  return p;
}

TriadModel gyro_model(const Eigen::VectorXd& p, const Eigen::Vector3d& bias) {
  TriadModel m;
  m.T << 1.0, -p(0), p(1), p(2), 1.0, -p(3), -p(4), p(5), 1.0;
  m.K = p.segment<3>(6);
  m.b = bias;
  return m;
}

PoseCoverage pose_coverage(const std::vector<Eigen::Vector3d>& u) {
  PoseCoverage c;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  c.positive_per_axis.setZero();
  c.negative_per_axis.setZero();
  for (const auto& v : u) {
    const Eigen::Vector3d n = v.normalized();
    S += n * n.transpose();
    for (int k = 0; k < 3; ++k) {
      if (n(k) > 0.5) ++c.positive_per_axis(k);
      if (n(k) < -0.5) ++c.negative_per_axis(k);
    }
  }
  if (!u.empty()) S /= static_cast<double>(u.size());
  std::vector<Eigen::Vector3d> centres;
  for (const auto& v : u) {
    const Eigen::Vector3d n = v.normalized();
    bool near = false;
    for (const auto& c0 : centres) near = near || n.dot(c0) > std::cos(10.0 * std::numbers::pi / 180.0);
    if (!near) centres.push_back(n);
  }
  c.distinct_directions = static_cast<int>(centres.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  c.eigenvalues = es.eigenvalues();
  c.eigenvectors = es.eigenvectors();
  c.ratio = c.eigenvalues(2) > 0.0 ? std::max(c.eigenvalues(0), 0.0) / c.eigenvalues(2) : 0.0;
  return c;
}

NormStats norm_stats(const std::vector<Eigen::Vector3d>& a, double g) {
  NormStats s;
  if (a.empty()) return s;
  double sum = 0.0, sum2 = 0.0;
  for (const auto& v : a) {
    const double e = std::abs(v.norm() - g);
    sum += e;
    sum2 += e * e;
    s.max_abs = std::max(s.max_abs, e);
  }
  s.mean_abs = sum / static_cast<double>(a.size());
  s.rms = std::sqrt(sum2 / static_cast<double>(a.size()));
  return s;
}

namespace {

std::string axis_advice() {
  return "record at least 12 static poses of 2-5 s each, with each axis pointing up and down and a few tilted "
         "in between (e.g. the 6 faces of a box plus 6-12 poses on its edges), after the initial still interval";
}

}  // namespace

AccelFitResult fit_accelerometer(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& acc_raw,
                                 const std::vector<SampleInterval>& intervals, const MultiPositionOptions& opt) {
  const std::string& src = opt.detect.source_name;
  const double g = opt.gravity_mps2;
  AccelFitResult res;
  const std::size_t N = intervals.size();
  if (N < std::max<std::size_t>(opt.min_poses, 9)) {
    std::ostringstream os;
    os << "not enough static poses for the 9-parameter accelerometer model: found " << N << ", need at least "
       << std::max<std::size_t>(opt.min_poses, 9)
       << "; try another --threshold-multiplier or a shorter --min-static-s, or " << axis_advice();
    throw InputError(src, 0, "", os.str());
  }
  std::vector<Eigen::Vector3d> means(N);
  for (std::size_t i = 0; i < N; ++i) means[i] = interval_mean(acc_raw, intervals[i]);
  // Initial guess.
  Eigen::Vector3d b0 = opt.acc_init_bias;
  if (!opt.acc_init_bias_set) {
    Eigen::Vector3d lo = means[0], hi = means[0];
    for (const auto& m : means) {
      lo = lo.cwiseMin(m);
      hi = hi.cwiseMax(m);
    }
    b0 = 0.5 * (lo + hi);
  }
  Eigen::Vector3d K0 = opt.acc_init_scale;
  if (!opt.acc_init_scale_set) {
    double s = 0.0;
    for (const auto& m : means) s += (m - b0).norm();
    const double k = g / (s / static_cast<double>(N));
    K0 = Eigen::Vector3d::Constant(k);
  }
  res.initial.K = K0;
  res.initial.b = b0;
  // Coverage of gravity directions (from the initial guess; scale sign does not matter for span).
  std::vector<Eigen::Vector3d> u(N);
  for (std::size_t i = 0; i < N; ++i) u[i] = res.initial.apply(means[i]).normalized();
  res.coverage = pose_coverage(u);
  if (res.coverage.ratio < opt.min_coverage_ratio) {
    std::ostringstream os;
    os << "static poses do not span 3-D (eigenvalues of the gravity-direction scatter " << res.coverage.eigenvalues(0)
       << ", " << res.coverage.eigenvalues(1) << ", " << res.coverage.eigenvalues(2) << "; ratio "
       << res.coverage.ratio << " < " << opt.min_coverage_ratio
       << "): the poses were all taken by rotating about one axis, so bias and scale cannot be separated; "
       << axis_advice();
    throw InputError(src, 0, "", os.str());
  }
  if (res.coverage.distinct_directions < static_cast<int>(opt.min_distinct_directions)) {
    std::ostringstream os;
    os << "the " << N << " static poses show only " << res.coverage.distinct_directions
       << " distinct gravity directions (more than 10 deg apart), need at least " << opt.min_distinct_directions
       << ": many poses repeat the same orientation; " << axis_advice();
    throw InputError(src, 0, "", os.str());
  }
  auto f = [&](const Eigen::VectorXd& p) {
    const TriadModel m = acc_model(p);
    Eigen::VectorXd r(static_cast<Eigen::Index>(N));
    for (std::size_t i = 0; i < N; ++i) r(static_cast<Eigen::Index>(i)) = m.apply(means[i]).norm() - g;
    return r;
  };
  const LmResult lm = levenberg_marquardt(f, acc_params(res.initial), opt.lm);
  res.model = acc_model(lm.x);
  res.iterations = lm.iterations;
  res.converged = lm.converged;
  res.diagnostics = fit_diagnostics(lm.jacobian, lm.residual);
  if (res.diagnostics.rank < 9) {
    throw InputError(src, 0, "",
                     "accelerometer fit is rank deficient (rank " + std::to_string(res.diagnostics.rank) +
                         " of 9): the poses cannot determine bias, scale and misalignment; " + axis_advice());
  }
  const double mis = lm.x.head<3>().cwiseAbs().maxCoeff();
  if (!res.converged || res.diagnostics.condition_number > opt.max_condition || mis > opt.max_misalignment_rad) {
    std::ostringstream os;
    os << "accelerometer fit is not determined by these poses (" << (res.converged ? "converged" : "did not converge")
       << ", condition number " << res.diagnostics.condition_number << " (limit " << opt.max_condition
       << "), largest misalignment " << mis << " rad (limit " << opt.max_misalignment_rad
       << "), gravity-direction eigenvalues " << res.coverage.eigenvalues.transpose()
       << "); the poses are too few or too similar; " << axis_advice();
    throw InputError(src, 0, "", os.str());
  }
  std::vector<Eigen::Vector3d> before(N), after(N);
  res.poses.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    auto& p = res.poses[i];
    p.interval = intervals[i];
    p.t_begin_s = t_s[intervals[i].begin];
    p.t_end_s = t_s[intervals[i].end - 1];
    p.raw_mean = means[i];
    before[i] = res.initial.apply(means[i]);
    after[i] = res.model.apply(means[i]);
    p.norm_before_mps2 = before[i].norm();
    p.norm_after_mps2 = after[i].norm();
  }
  res.before = norm_stats(before, g);
  res.after = norm_stats(after, g);
  return res;
}

Eigen::Matrix3d integrate_rotation(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& w,
                                   std::size_t begin, std::size_t end) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = begin; k < end && k + 1 < t_s.size(); ++k) {
    const Eigen::Vector3d th = w[k] * (t_s[k + 1] - t_s[k]);
    const double a = th.norm();
    if (a > 0.0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a, th / a));
  }
  return q.normalized().toRotationMatrix();
}

GyroFitResult fit_gyroscope(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& gyro_raw,
                            const std::vector<Eigen::Vector3d>& acc_cal,
                            const std::vector<SampleInterval>& intervals, const MultiPositionOptions& opt) {
  const std::string& src = opt.detect.source_name;
  GyroFitResult res;
  const std::size_t N = intervals.size();
  if (N < 4)
    throw InputError(src, 0, "", "not enough static poses for the gyro fit: need at least 4 (3 rotations), found " +
                                     std::to_string(N) + "; " + axis_advice());
  const Eigen::Vector3d bias = interval_mean(gyro_raw, intervals[0]);
  res.initial.K = opt.gyro_init_scale;
  res.initial.b = bias;
  std::vector<Eigen::Vector3d> u(N);
  for (std::size_t i = 0; i < N; ++i) u[i] = interval_mean(acc_cal, intervals[i]).normalized();
  // Bias-removed raw samples of every motion segment, [end of pose i, begin of pose i+1).
  std::vector<std::vector<Eigen::Vector3d>> seg_raw(N - 1);
  std::vector<std::vector<double>> seg_dt(N - 1);
  for (std::size_t i = 0; i + 1 < N; ++i) {
    for (std::size_t k = intervals[i].end - 1; k < intervals[i + 1].begin; ++k) {
      seg_raw[i].push_back(gyro_raw[k] - bias);
      seg_dt[i].push_back(t_s[k + 1] - t_s[k]);
    }
  }
  auto rotate_all = [&](const TriadModel& m, std::vector<Eigen::Matrix3d>& C) {
    C.resize(N - 1);
    const Eigen::Matrix3d TK = m.T * m.K.asDiagonal();
    for (std::size_t i = 0; i + 1 < N; ++i) {
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      for (std::size_t k = 0; k < seg_raw[i].size(); ++k) {
        const Eigen::Vector3d th = TK * seg_raw[i][k] * seg_dt[i][k];
        const double a = th.norm();
        if (a > 0.0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a, th / a));
      }
      C[i] = q.normalized().toRotationMatrix();
    }
  };
  auto f = [&](const Eigen::VectorXd& p) {
    std::vector<Eigen::Matrix3d> C;
    rotate_all(gyro_model(p, bias), C);
    Eigen::VectorXd r(static_cast<Eigen::Index>(3 * (N - 1)));
    for (std::size_t i = 0; i + 1 < N; ++i)
      r.segment<3>(static_cast<Eigen::Index>(3 * i)) = u[i + 1] - C[i].transpose() * u[i];
    return r;
  };
  auto angles = [&](const TriadModel& m, std::vector<double>& err, std::vector<double>* rot) {
    std::vector<Eigen::Matrix3d> C;
    rotate_all(m, C);
    err.resize(N - 1);
    if (rot) rot->resize(N - 1);
    for (std::size_t i = 0; i + 1 < N; ++i) {
      const Eigen::Vector3d pred = C[i].transpose() * u[i];
      err[i] = std::atan2(pred.cross(u[i + 1]).norm(), pred.dot(u[i + 1]));
      if (rot) (*rot)[i] = Eigen::AngleAxisd(C[i]).angle();
    }
  };
  auto rms = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  };
  angles(res.initial, res.residual_before_rad, nullptr);
  res.rms_before_rad = rms(res.residual_before_rad);
  const LmResult lm = levenberg_marquardt(f, gyro_params(res.initial), opt.lm);
  res.model = gyro_model(lm.x, bias);
  res.iterations = lm.iterations;
  res.converged = lm.converged;
  res.diagnostics = fit_diagnostics(lm.jacobian, lm.residual);
  if (res.diagnostics.rank < 9)
    throw InputError(src, 0, "",
                     "gyro fit is rank deficient (rank " + std::to_string(res.diagnostics.rank) +
                         " of 9): the rotations between poses do not turn the unit about all three axes; " +
                         axis_advice());
  angles(res.model, res.residual_after_rad, &res.rotation_angle_rad);
  res.rms_after_rad = rms(res.residual_after_rad);
  return res;
}

MultiPositionResult calibrate_multi_position(const std::vector<double>& t_s,
                                             const std::vector<Eigen::Vector3d>& acc_raw,
                                             const std::vector<Eigen::Vector3d>& gyro_raw,
                                             const MultiPositionOptions& opt) {
  MultiPositionResult r;
  r.detection = detect_static_intervals(t_s, acc_raw, opt.detect);
  r.acc = fit_accelerometer(t_s, acc_raw, r.detection.intervals, opt);
  if (!gyro_raw.empty() && opt.fit_gyro) {
    if (gyro_raw.size() != acc_raw.size())
      throw InputError(opt.detect.source_name, 0, "", "gyro and accelerometer sample counts differ");
    std::vector<Eigen::Vector3d> acc_cal(acc_raw.size());
    for (std::size_t i = 0; i < acc_raw.size(); ++i) acc_cal[i] = r.acc.model.apply(acc_raw[i]);
    r.gyro = fit_gyroscope(t_s, gyro_raw, acc_cal, r.detection.intervals, opt);
    r.has_gyro = true;
  }
  return r;
}

SyntheticImu simulate_multi_position(const SyntheticImuSpec& sp) {
  SyntheticImu out;
  std::mt19937_64 eng(sp.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double dt = 1.0 / sp.rate_hz;
  const Eigen::Matrix3d Ainv = (sp.acc_truth.T * sp.acc_truth.K.asDiagonal()).inverse();
  const Eigen::Matrix3d Ginv = (sp.gyro_truth.T * sp.gyro_truth.K.asDiagonal()).inverse();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body -> world
  const Eigen::Vector3d f_n(0.0, 0.0, -sp.gravity_mps2);    // specific force at rest, z down
  double t = 0.0;
  auto emit = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d f_b = q.conjugate() * f_n;
    Eigen::Vector3d na(nd(eng), nd(eng), nd(eng)), ng(nd(eng), nd(eng), nd(eng));
    out.t_s.push_back(t);
    out.acc_raw.push_back(Ainv * f_b + sp.acc_truth.b + sp.acc_noise_counts * na);
    out.gyro_raw.push_back(Ginv * w + sp.gyro_truth.b + sp.gyro_noise_counts * ng);
    const Eigen::Vector3d th = w * dt;
    const double a = th.norm();
    if (a > 0.0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(a, th / a))).normalized();
    t += dt;
  };
  const auto n_init = static_cast<std::size_t>(std::round(sp.init_still_s / dt));
  const auto n_pose = static_cast<std::size_t>(std::round(sp.pose_s / dt));
  const auto n_move = static_cast<std::size_t>(std::round(sp.move_s / dt));
  for (std::size_t i = 0; i < n_init; ++i) emit(Eigen::Vector3d::Zero());
  for (std::size_t p = 0; p < sp.poses; ++p) {
    Eigen::Vector3d axis(nd(eng), nd(eng), nd(eng));
    axis.normalize();
    const double angle = (60.0 + 90.0 * ud(eng)) * std::numbers::pi / 180.0;
    // rate(t) = A sin^2(pi t / T), integral over T = A T / 2 = angle.
    const double A = 2.0 * angle / sp.move_s;
    for (std::size_t k = 0; k < n_move; ++k) {
      const double s = std::sin(std::numbers::pi * (static_cast<double>(k) + 0.5) / static_cast<double>(n_move));
      emit(axis * (A * s * s));
    }
    for (std::size_t k = 0; k < n_pose; ++k) emit(Eigen::Vector3d::Zero());
  }
  return out;
}

}  // namespace memsnav::calib
