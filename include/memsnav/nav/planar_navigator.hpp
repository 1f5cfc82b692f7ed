#pragma once
// Planar strapdown for the report's hardware (2-axis accelerometer + yaw gyro): heading by the
// trapezoidal rule on w_ib_b.z, the body acceleration rotated into n at every sample (clockwise
// heading: body x at psi points along (cos psi, sin psi) in n), trapezoidal velocity and position.
// The specific force is used as acceleration: the calibration removed gravity's projection on a level
// board (tilt is not modelled). A still period holds the velocity at zero.
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav {

class PlanarNavigator final : public Navigator {
 public:
  explicit PlanarNavigator(const NavConfig& config);
  std::string_view name() const override { return "planar"; }
  AxisMask required_axes() const override { return kPlanarAxes; }
  void reset(const NavInit& init) override;
  void push(const ImuSample& s) override;
  NavState state() const override;
  void still_start(std::int64_t t_ns) override;
  void still_end(std::int64_t t_ns) override;

 private:
  void accel_n(const ImuSample& s, double& an_x, double& an_y) const;
  NavState st_;
  double r_prev_ = 0.0;   // yaw rate of the previous sample, rad/s
  double ax_ = 0.0, ay_ = 0.0;  // n-frame acceleration of the previous sample, m/s^2
};

}  // namespace memsnav::nav
