#pragma once
// The 3-D inertial state and its 15-state error layout, shared by the strapdown, the error-state
// Kalman filter, the zero-velocity updates and every aiding update (nav/aiding.hpp): one layout, one
// measurement type, one numerically safe update, so that a new aiding source is a function that
// returns an Update and nothing else.
//
// Error state (order fixed, index constants below):
//   dp (m, n), dv (m/s, n), dtheta (rad, n), dba (m/s^2, b), dbg (rad/s, b).
// Attitude error convention: R_nb_true = (I + [dtheta x]) R_nb_est, i.e. a small rotation of the
// estimated body-to-navigation rotation, resolved in n (the convention of OpenShoe and pyshoe).
// Biases: f_true = f_measured - b_a, w_true = w_measured - b_g.
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace memsnav::nav::ins {

inline constexpr int kPos = 0;
inline constexpr int kVel = 3;
inline constexpr int kAtt = 6;
inline constexpr int kAccBias = 9;
inline constexpr int kGyroBias = 12;
inline constexpr int kStates = 15;
/// Largest measurement dimension an Update carries.
inline constexpr int kMaxMeas = 6;

using ErrorVector = Eigen::Matrix<double, kStates, 1>;
using ErrorCov = Eigen::Matrix<double, kStates, kStates>;

/// Nominal 3-D state with its error covariance.
struct InsState {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();      ///< m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();      ///< m/s
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  ///< body -> navigation
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero();         ///< accelerometer bias, m/s^2, body
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();         ///< gyro bias, rad/s, body
  ErrorCov P = ErrorCov::Identity();                     ///< error covariance, SI units squared
};

/// A linearised measurement of dimension m (1..kMaxMeas): residual r = z - h(x_est), Jacobian H of
/// h with respect to the error state, measurement noise covariance R. Rows beyond m are ignored.
struct Update {
  int m = 0;
  Eigen::Matrix<double, kMaxMeas, 1> r = Eigen::Matrix<double, kMaxMeas, 1>::Zero();
  Eigen::Matrix<double, kMaxMeas, kStates> H = Eigen::Matrix<double, kMaxMeas, kStates>::Zero();
  Eigen::Matrix<double, kMaxMeas, kMaxMeas> R = Eigen::Matrix<double, kMaxMeas, kMaxMeas>::Zero();
  std::string_view name;  ///< "zupt", "gnss", ... (static storage)
};

/// Normalised innovation squared r' S^-1 r with S = H P H' + R (chi-square with m degrees of
/// freedom when the filter is consistent): for gating before apply_update.
double nis(const InsState& x, const Update& u);

/// Kalman update in Joseph form, P exactly symmetric afterwards (when every row of H is a unit vector,
/// as for ZUPT, ZARU and position fixes, in the arrangement P + E K' + (E K')', E = K S/2 - P H', which
/// is the Joseph form for any gain; otherwise symmetrised); the error estimate is injected into the
/// nominal state (attitude by a left-multiplied rotation per the convention above) and reset to zero.
/// Returns the NIS of the update. Throws std::invalid_argument when m is out of 1..kMaxMeas or S is not
/// positive definite.
double apply_update(InsState& x, const Update& u);

/// Skew-symmetric cross-product matrix: skew(a) * b = a x b.
Eigen::Matrix3d skew(const Eigen::Vector3d& a);
/// Rotation by the vector theta (rad; axis * angle), exact for any angle.
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& theta);

}  // namespace memsnav::nav::ins
