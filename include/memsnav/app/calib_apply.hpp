#pragma once
// Job `calib apply`: apply a stored triad calibration (multi-position or bias) to a recording; writes a
// calibrated CSV in m/s^2 and rad/s whose first line records the calibration id, and integrates the
// calibrated gyro (a turn check).
#include <Eigen/Core>
#include <string>

#include "memsnav/app/calib_input.hpp"

namespace memsnav::app {

struct ApplyRequest {
  ImuInput input;
  std::string calibration;         ///< calibration id (with store) or path to a calibration YAML
  std::string store;               ///< calibration store root; empty: calibration is a path
  std::string out;                 ///< output CSV; empty = none
  bool uniform_dt = false;         ///< sample index x mean dt (always for mpu6050)
  double gyro_bias_from_first_s = 0.0;  ///< s, > 0: re-estimate the gyro bias from the start of this recording
};

struct ApplyResult {
  std::string calibration_id;
  std::size_t samples = 0;
  bool has_gyro = false;                                  ///< gyro calibrated and integrated
  Eigen::Vector3d integrated_rad = Eigen::Vector3d::Zero();  ///< rad, sum of w dt per body axis
  double net_rotation_rad = 0.0;                          ///< rad, angle of the integrated rotation
};

ApplyResult calib_apply(const ApplyRequest& request);

}  // namespace memsnav::app
