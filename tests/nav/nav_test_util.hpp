#pragma once
// SI samples built by hand for the navigation tests (t in ns, specific force in m/s^2, rate in rad/s).
#include <Eigen/Core>
#include <cstdint>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/ins_navigator.hpp"

namespace memsnav::test {

/// The report's planar hardware: x/y specific force and the yaw rate.
inline nav::ImuSample planar_sample(std::int64_t t_ns, double fx, double fy, double wz) {
  nav::ImuSample s;
  s.t_ns = t_ns;
  s.f_ib_b = Eigen::Vector3d(fx, fy, 0.0);
  s.w_ib_b = Eigen::Vector3d(0.0, 0.0, wz);
  s.present = nav::kPlanarAxes;
  return s;
}

/// A full 3-axis IMU sample: angular rate w (rad/s) and specific force f (m/s^2), body frame.
inline nav::ImuSample imu_sample(std::int64_t t_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& f) {
  nav::ImuSample s;
  s.t_ns = t_ns;
  s.w_ib_b = w;
  s.f_ib_b = f;
  s.present = nav::kImuAxes;
  return s;
}

}  // namespace memsnav::test
