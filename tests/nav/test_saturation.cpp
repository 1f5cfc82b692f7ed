// Saturation and shock policy: clipped axes inflate the process noise, veto stance decisions for the
// detector window plus the hold-off, and count towards the all-clipped bad-input check.
#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "memsnav/nav/saturation.hpp"

using namespace memsnav::nav;

namespace {
ImuSample sample(std::int64_t t_ns, bool acc_z_clipped = false, bool gyro_y_clipped = false) {
  ImuSample s;
  s.t_ns = t_ns;
  s.present = kAccX | kAccY | kAccZ | kGyroX | kGyroY | kGyroZ;
  s.acc_clipped[2] = acc_z_clipped;
  s.gyro_clipped[1] = gyro_y_clipped;
  return s;
}
}  // namespace

TEST(Saturation, InflationOnlyOnClippedAxes) {
  SaturationConfig cfg;
  const auto none = saturation::inflation(sample(0), 0.01, cfg);
  EXPECT_FALSE(none.any());
  const auto inf = saturation::inflation(sample(0, true, true), 0.01, cfg);
  EXPECT_TRUE(inf.any());
  EXPECT_DOUBLE_EQ(inf.vel_var_b.z(), (cfg.acc_excess_sigma_mps2 * 0.01) * (cfg.acc_excess_sigma_mps2 * 0.01));
  EXPECT_DOUBLE_EQ(inf.vel_var_b.x(), 0.0);
  EXPECT_DOUBLE_EQ(inf.att_var_b.y(), (cfg.gyro_excess_sigma_radps * 0.01) * (cfg.gyro_excess_sigma_radps * 0.01));
  EXPECT_DOUBLE_EQ(inf.att_var_b.z(), 0.0);
  // A clipped flag on an axis the recording does not carry means nothing.
  ImuSample planar = sample(0, true);
  planar.present = kPlanarAxes;
  EXPECT_FALSE(saturation::inflation(planar, 0.01, cfg).any());
  EXPECT_FALSE(saturation::clipped(planar));
}

TEST(Saturation, InflateRotatesIntoNavigationFrame) {
  SaturationConfig cfg;
  const auto inf = saturation::inflation(sample(0, true), 0.01, cfg);  // body z clipped
  // Body pitched 90 deg nose-up: body z points along -n x... P grows along n x, not n z.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(std::numbers::pi / 2.0, Eigen::Vector3d::UnitY()));
  ins::ErrorCov P = ins::ErrorCov::Identity() * 1e-6;
  saturation::inflate(P, q, inf);
  EXPECT_NEAR(P(ins::kVel, ins::kVel), 1e-6 + inf.vel_var_b.z(), 1e-15);
  EXPECT_NEAR(P(ins::kVel + 2, ins::kVel + 2), 1e-6, 1e-15);
  EXPECT_NEAR(P(ins::kAtt, ins::kAtt), 1e-6, 1e-15);
  EXPECT_TRUE(P.isApprox(P.transpose()));
}

TEST(Saturation, NoStanceDecisionWithinWindowPlusHoldOff) {
  SaturationConfig cfg;
  cfg.hold_off_s = 0.05;
  saturation::ClipGuard g;
  const std::int64_t ms = 1'000'000;
  saturation::note(g, sample(0));
  EXPECT_TRUE(saturation::zupt_allowed(g, 0, 0.05, cfg));
  saturation::note(g, sample(10 * ms, true));  // heel strike
  saturation::note(g, sample(20 * ms));
  EXPECT_FALSE(saturation::zupt_allowed(g, 20 * ms, 0.05, cfg));
  EXPECT_FALSE(saturation::zupt_allowed(g, 110 * ms, 0.05, cfg));  // exactly window + hold-off
  EXPECT_TRUE(saturation::zupt_allowed(g, 111 * ms, 0.05, cfg));
  EXPECT_EQ(g.clipped_samples, 1U);
  EXPECT_EQ(g.samples, 3U);
  std::vector<ImuSample> w(3);
  for (int i = 0; i < 3; ++i) w[static_cast<std::size_t>(i)] = sample(i, false, i == 1);
  EXPECT_TRUE(saturation::window_clipped(w));
  EXPECT_FALSE(saturation::window_clipped(std::span(w).first(1)));
}

TEST(Saturation, ClippedFraction) {
  std::vector<ImuSample> s;
  for (int i = 0; i < 10; ++i) s.push_back(sample(i, i < 3));
  EXPECT_DOUBLE_EQ(saturation::clipped_fraction(s), 0.3);
  EXPECT_DOUBLE_EQ(saturation::clipped_fraction({}), 0.0);
  for (auto& x : s) x.acc_clipped[2] = true;
  EXPECT_GT(saturation::clipped_fraction(s), SaturationConfig{}.max_clipped_fraction);
}
