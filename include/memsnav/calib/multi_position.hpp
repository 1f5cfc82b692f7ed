#pragma once
// Multi-position calibration of a 3-axis accelerometer and gyroscope from raw counts, without a
// turntable (the method of imu_tk, Tedaldi, Pretto & Menegatti, ICRA 2014; written from the paper's
// equations, not from its code):
//   accelerometer  a = T_a K_a (raw - b_a)   T_a upper-triangular, unit diagonal, 3 angles (rad);
//                                             K_a diag scale (m/s^2 per count); b_a bias (counts) = 9 params,
//                  fitted so that |a| = g in every static pose (Levenberg-Marquardt);
//   gyroscope      w = T_g K_g (raw - b_g)   T_g unit diagonal, 6 off-diagonal angles (rad); K_g diag
//                                             (rad/s per count); b_g from the initial still interval = 12,
//                  the 9 non-bias parameters fitted by integrating w between consecutive static poses and
//                  matching the gravity direction the calibrated accelerometer measures in the next pose.
// Everything here is pure; readers and the CLI live in src/io and apps/.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "memsnav/calib/lm.hpp"
#include "memsnav/calib/static_detect.hpp"

namespace memsnav::calib {

/// The triad model y = T K (raw - b). T has unit diagonal (misalignment, small angles in rad).
struct TriadModel {
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();  ///< misalignment, dimensionless
  Eigen::Vector3d K = Eigen::Vector3d::Ones();      ///< scale, output units per count
  Eigen::Vector3d b = Eigen::Vector3d::Zero();      ///< bias, counts
  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const { return T * (K.asDiagonal() * (raw - b)); }
};

/// Accelerometer parameter vector [a_yz a_zy a_zx | Kx Ky Kz | bx by bz] <-> model (imu_tk layout:
/// T = [1 -a_yz a_zy; 0 1 -a_zx; 0 0 1]).
Eigen::VectorXd acc_params(const TriadModel& m);
TriadModel acc_model(const Eigen::VectorXd& p);
/// Gyro misalignment+scale vector [g_yz g_zy g_xz g_zx g_xy g_yx | Kx Ky Kz] <-> model with given bias
/// (T = [1 -g_yz g_zy; g_xz 1 -g_zx; -g_xy g_yx 1]).
Eigen::VectorXd gyro_params(const TriadModel& m);
TriadModel gyro_model(const Eigen::VectorXd& p, const Eigen::Vector3d& bias);

struct MultiPositionOptions {
  double gravity_mps2 = 9.81744;           ///< local gravity magnitude, m/s^2 (imu_tk example's value)
  StaticDetectOptions detect;              ///< static-interval detection
  /// Initial accelerometer guess. When acc_init_bias_set is false the bias starts at the mid-range of
  /// the pose means per axis; the scale then starts at g / mean |raw - b0| (isotropic, from the data).
  bool acc_init_bias_set = false;
  Eigen::Vector3d acc_init_bias = Eigen::Vector3d::Zero();   ///< counts
  bool acc_init_scale_set = false;
  Eigen::Vector3d acc_init_scale = Eigen::Vector3d::Ones();  ///< m/s^2 per count (sign allowed)
  Eigen::Vector3d gyro_init_scale = Eigen::Vector3d::Ones(); ///< rad/s per count (sign allowed)
  bool fit_gyro = true;
  std::size_t min_poses = 12;             ///< fewer static poses -> InputError (9 is the bare minimum)
  double min_coverage_ratio = 0.02;       ///< smallest/largest eigenvalue of sum u u^T below this -> error
  std::size_t min_distinct_directions = 6; ///< fewer distinct gravity directions (> 10 deg apart) -> error
  double max_condition = 1e3;             ///< column-scaled Jacobian condition number above this -> error
  double max_misalignment_rad = 0.2;      ///< a fitted misalignment angle beyond this is implausible -> error
  LmOptions lm;
};

/// How well the poses sample the sphere of gravity directions u_i = a_i/|a_i| in the sensor frame.
struct PoseCoverage {
  Eigen::Vector3d eigenvalues;        ///< of (1/N) sum u u^T, ascending, sum = 1 (1/3 each = ideal)
  Eigen::Matrix3d eigenvectors;       ///< columns, matching eigenvalues
  double ratio = 0.0;                 ///< smallest/largest eigenvalue (1 = isotropic, 0 = degenerate)
  Eigen::Vector3i positive_per_axis;  ///< poses with u_i(axis) > +0.5
  Eigen::Vector3i negative_per_axis;  ///< poses with u_i(axis) < -0.5
  int distinct_directions = 0;        ///< clusters of directions more than 10 deg apart
};
PoseCoverage pose_coverage(const std::vector<Eigen::Vector3d>& directions);

struct PoseResidual {
  SampleInterval interval;
  double t_begin_s = 0.0, t_end_s = 0.0;  ///< s
  Eigen::Vector3d raw_mean;               ///< counts
  double norm_before_mps2 = 0.0;          ///< |a| with the initial guess, m/s^2
  double norm_after_mps2 = 0.0;           ///< |a| calibrated, m/s^2
};

struct NormStats {
  double mean_abs = 0.0, rms = 0.0, max_abs = 0.0;  ///< of | |a| - g |, m/s^2
};

struct AccelFitResult {
  TriadModel initial;                ///< the starting guess
  TriadModel model;                  ///< fitted
  std::vector<PoseResidual> poses;
  NormStats before, after;
  PoseCoverage coverage;
  FitDiagnostics diagnostics;        ///< residual units m/s^2, parameter order as acc_params
  int iterations = 0;
  bool converged = false;
};

struct GyroFitResult {
  TriadModel initial;
  TriadModel model;
  std::vector<double> residual_before_rad;  ///< per transition: angle between predicted and measured gravity, rad
  std::vector<double> residual_after_rad;   ///< same after the fit, rad
  std::vector<double> rotation_angle_rad;   ///< per transition: integrated rotation angle, rad
  double rms_before_rad = 0.0, rms_after_rad = 0.0;
  FitDiagnostics diagnostics;               ///< residual units: unit-vector components; order gyro_params
  int iterations = 0;
  bool converged = false;
};

struct MultiPositionResult {
  StaticDetection detection;
  AccelFitResult acc;
  bool has_gyro = false;
  GyroFitResult gyro;
};

/// Fit the accelerometer model to static-pose means. Throws InputError (detect.source_name) when there
/// are fewer than min_poses poses or their gravity directions do not span 3-D, saying what to record.
AccelFitResult fit_accelerometer(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& acc_raw,
                                 const std::vector<SampleInterval>& intervals, const MultiPositionOptions& options);

/// Fit the gyro model (bias = mean raw over intervals[0]) by integrating between consecutive intervals.
/// dt per sample is t_s[k+1] - t_s[k]; pass uniform timestamps to integrate with index x mean dt.
GyroFitResult fit_gyroscope(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& gyro_raw,
                            const std::vector<Eigen::Vector3d>& acc_calibrated,
                            const std::vector<SampleInterval>& intervals, const MultiPositionOptions& options);

/// Whole pipeline: detect, fit accelerometer, then (if gyro_raw non-empty and fit_gyro) the gyro.
MultiPositionResult calibrate_multi_position(const std::vector<double>& t_s,
                                             const std::vector<Eigen::Vector3d>& acc_raw,
                                             const std::vector<Eigen::Vector3d>& gyro_raw,
                                             const MultiPositionOptions& options);

/// Rotation matrix C (body at end -> body at start) from integrating w (rad/s) over samples
/// [begin, end) with exact per-sample exponentials, dt_k = t[k+1] - t[k].
Eigen::Matrix3d integrate_rotation(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& w_radps,
                                   std::size_t begin, std::size_t end);

/// A synthetic multi-position recording with known truth (for tests and `memsnav calib simulate`).
struct SyntheticImuSpec {
  TriadModel acc_truth;                 ///< raw = (T K)^-1 f + b
  TriadModel gyro_truth;                ///< raw = (T K)^-1 w + b
  double gravity_mps2 = 9.81744;        ///< m/s^2
  double rate_hz = 100.0;               ///< Hz
  double init_still_s = 30.0;           ///< s
  std::size_t poses = 24;               ///< static poses after the initial one
  double pose_s = 4.0;                  ///< s per pose
  double move_s = 2.0;                  ///< s per rotation between poses
  double acc_noise_counts = 2.0;        ///< white noise std per sample, counts
  double gyro_noise_counts = 2.0;       ///< counts
  std::uint64_t seed = 1;
};
struct SyntheticImu {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> acc_raw, gyro_raw;
};
/// Rotations between poses: random axis, 60-150 deg, smooth (sin^2) rate profile; reproducible from seed.
SyntheticImu simulate_multi_position(const SyntheticImuSpec& spec);

/// Gravity-norm statistics of | |a_i| - g | over a set of vectors, m/s^2.
NormStats norm_stats(const std::vector<Eigen::Vector3d>& a, double g);

}  // namespace memsnav::calib
