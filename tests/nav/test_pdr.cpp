// Step-and-heading: Weinberg length and its calibration from one walk, step counting and heading on a
// synthetic waist-worn walk (level planar unit, and a 3-D unit pitched 30 deg whose yaw rate must be
// taken about gravity), gyro bias re-estimated at a stop.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/pdr.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav;

namespace {

using memsnav::units::kPi;
using memsnav::units::kStandardGravity;

struct PdrWalk {
  double rate_hz = 100.0;
  double still_s = 3.0;      // at the start (bias re-estimation)
  double walk_s = 20.0;
  double step_hz = 2.0;
  double amp_mps2 = 2.0;     // peak of the per-step oscillation
  double turn_start_s = 10.0, turn_s = 2.0, turn_rad = kPi / 2.0;  // during the walk, clockwise
  double gyro_bias_radps = 0.01;
  double pitch_rad = 0.0;
  bool three_d = true;
};

double heading_true(const PdrWalk& w, double tw) {
  if (tw < w.turn_start_s) return 0.0;
  if (tw > w.turn_start_s + w.turn_s) return w.turn_rad;
  return w.turn_rad * (tw - w.turn_start_s) / w.turn_s;
}

std::vector<nav::ImuSample> make_walk(const PdrWalk& w) {
  std::vector<nav::ImuSample> out;
  const int n = static_cast<int>((w.still_s + w.walk_s + 2.0) * w.rate_hz);
  const Eigen::Matrix3d R_bn = Eigen::AngleAxisd(w.pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix().transpose();
  for (int k = 0; k < n; ++k) {
    const double t = k / w.rate_hz, tw = t - w.still_s;
    const bool walking = tw >= 0.0 && tw < w.walk_s;
    const double osc = walking ? w.amp_mps2 * std::sin(2.0 * kPi * w.step_hz * tw) : 0.0;
    const bool turning = walking && tw >= w.turn_start_s && tw < w.turn_start_s + w.turn_s;
    const double r = turning ? w.turn_rad / w.turn_s : 0.0;
    nav::ImuSample s;
    s.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    if (w.three_d) {
      // Level frame: vertical bounce on top of gravity (z down), rotation about the vertical; the
      // unit is pitched in that frame.
      s.f_ib_b = R_bn * Eigen::Vector3d(0.0, 0.0, -kStandardGravity + osc);
      s.w_ib_b = R_bn * Eigen::Vector3d(0.0, 0.0, r) + Eigen::Vector3d(0.0, 0.0, w.gyro_bias_radps);
      s.present = nav::kAccX | nav::kAccY | nav::kAccZ | nav::kGyroX | nav::kGyroY | nav::kGyroZ;
    } else {
      s.f_ib_b = Eigen::Vector3d(osc, 0.0, 0.0);  // forward surge once per step
      s.w_ib_b = Eigen::Vector3d(0.0, 0.0, r + w.gyro_bias_radps);
      s.present = nav::kPlanarAxes;
    }
    out.push_back(s);
  }
  return out;
}

nav::NavConfig config() {
  nav::NavConfig c;
  c.rate_hz = 100.0;
  c.detector.kind = "shoe";  // force variance and rate energy: a straight walk does not turn
  c.detector.window = 10;
  c.detector.sigma_a_mps2 = 0.05;
  c.detector.sigma_w_radps = 0.02;
  c.detector.threshold = 1.0;
  c.pdr.peak_mps2 = 0.5;
  return c;
}

// Expected end point: one Weinberg step at each peak of the oscillation, along the true heading.
Eigen::Vector2d expected_end(const PdrWalk& w, double length) {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  for (double tw = 0.25 / w.step_hz; tw < w.walk_s; tw += 1.0 / w.step_hz) {
    const double psi = heading_true(w, tw);
    p += length * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  return p;
}

void run(nav::Navigator& n, const std::vector<nav::ImuSample>& v) {
  nav::NavInit init;
  init.t_ns = v.front().t_ns;
  n.reset(init);
  for (const auto& s : v) n.push(s);
}

}  // namespace

TEST(Weinberg, LengthAndCalibrationFromOneWalk) {
  EXPECT_NEAR(nav::weinberg_step_length(0.5, 3.0, -1.0), 0.5 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(nav::weinberg_step_length(0.5, 1.0, 1.0), 0.0);
  // Ten steps of range 16 m/s^2 (fourth root 2) over a 12 m walk: k = 12 / 20.
  const std::vector<double> ranges(10, 16.0);
  EXPECT_NEAR(nav::calibrate_weinberg_k(12.0, ranges), 0.6, 1e-12);
  EXPECT_THROW(nav::calibrate_weinberg_k(0.0, ranges), std::invalid_argument);
  EXPECT_THROW(nav::calibrate_weinberg_k(std::nan(""), ranges), std::invalid_argument);
  EXPECT_THROW(nav::calibrate_weinberg_k(5.0, {}), std::invalid_argument);
  EXPECT_THROW(nav::calibrate_weinberg_k(5.0, {0.0, -1.0}), std::invalid_argument);
}

TEST(Pdr, CountsStepsAndTurnsOnAPitchedThreeDUnit) {
  PdrWalk w;
  w.pitch_rad = kPi / 6.0;  // 30 deg: the body z rate is only cos(30) of the yaw rate
  const auto v = make_walk(w);
  nav::PdrNavigator n(config());
  run(n, v);
  EXPECT_EQ(n.steps().value(), 40U);
  EXPECT_NEAR(n.gyro_bias_radps(), w.gyro_bias_radps * std::cos(w.pitch_rad), 1e-3);
  EXPECT_NEAR(n.state().psi_nb, w.turn_rad, 0.02);  // within about 1 deg of the 90 deg turn
  const double length = nav::weinberg_step_length(config().pdr.weinberg_k, w.amp_mps2, -w.amp_mps2);
  EXPECT_NEAR(n.step_list().front().length_m, length, 0.03 * length);
  const Eigen::Vector2d end = expected_end(w, length);
  EXPECT_NEAR(n.state().p_nb_n.x(), end.x(), 0.05 * end.norm());
  EXPECT_NEAR(n.state().p_nb_n.y(), end.y(), 0.05 * end.norm());
}

TEST(Pdr, PlanarUnitAndCalibratedK) {
  PdrWalk w;
  w.three_d = false;
  const auto v = make_walk(w);
  nav::PdrNavigator n(config());
  run(n, v);
  EXPECT_EQ(n.steps().value(), 40U);
  EXPECT_NEAR(n.state().psi_nb, w.turn_rad, 0.02);
  // Calibrate k from this walk of known length (40 steps of 0.7 m), then the same walk measures it.
  const double walked = 40 * 0.7;
  std::vector<double> ranges;
  for (const auto& s : n.step_list()) ranges.push_back(s.a_max_mps2 - s.a_min_mps2);
  nav::NavConfig c = config();
  c.pdr.weinberg_k = nav::calibrate_weinberg_k(walked, ranges);
  nav::PdrNavigator m(c);
  run(m, v);
  double travelled = 0.0;
  for (const auto& s : m.step_list()) travelled += s.length_m;
  EXPECT_NEAR(travelled, walked, 1e-9);
  const Eigen::Vector2d end = expected_end(w, 0.7);
  EXPECT_NEAR((m.state().p_nb_n.head<2>() - end).norm(), 0.0, 0.05 * end.norm());
  // Without the still-period bias update the 0.01 rad/s bias turns the track by 0.2 rad over the walk.
  EXPECT_NEAR(n.gyro_bias_radps(), w.gyro_bias_radps, 1e-3);
}

TEST(Pdr, EventsRecalibrateAndBadTime) {
  nav::PdrNavigator n(config());
  EXPECT_TRUE(n.recalibrate());
  EXPECT_TRUE(n.state().still);
  EXPECT_EQ(n.steps().value(), 0U);
  n.still_start(0);
  n.push(nav::ImuSample{});
  EXPECT_THROW(n.push(nav::ImuSample{}), std::invalid_argument);
  EXPECT_FALSE(nav::make_navigator("planar", nav::NavConfig{})->steps().has_value());
  const auto p = nav::make_navigator("pdr", nav::NavConfig{});
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->steps().value(), 0U);
}
