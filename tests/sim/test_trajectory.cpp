// Truth trajectories: kinematic consistency (v = dp/dt, a = dv/dt, rate = dpsi/dt) and end states.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"
#include "memsnav/sim/trajectory.hpp"

using namespace memsnav;
using namespace memsnav::sim;

namespace {

// Central differences at many instants; tolerances scaled to the signal (h = 1e-5 s).
void check_consistency(const Trajectory& tr, double skip_near_jumps_period = 0.0, double jump_offset = 0.0) {
  const double h = 1e-5;
  const double T = tr.duration_s();
  int checked = 0;
  for (double t = 0.0137; t < T - 0.01; t += 0.0731) {
    const TruthState s = tr.at(t), sp = tr.at(t + h), sm = tr.at(t - h);
    const Eigen::Vector3d v_num = (sp.p_nb_n - sm.p_nb_n) / (2 * h);
    EXPECT_NEAR((v_num - s.v_nb_n).norm(), 0.0, 1e-5 * (1.0 + s.v_nb_n.norm())) << tr.name() << " t=" << t;
    bool near_jump = false;
    if (skip_near_jumps_period > 0.0) {
      const double ph = std::fmod(t - jump_offset + 10 * skip_near_jumps_period, skip_near_jumps_period);
      near_jump = ph < 2e-3 || ph > skip_near_jumps_period - 2e-3;
    }
    if (!near_jump) {
      const Eigen::Vector3d a_num = (sp.v_nb_n - sm.v_nb_n) / (2 * h);
      EXPECT_NEAR((a_num - s.a_nb_n).norm(), 0.0, 1e-4 * (1.0 + s.a_nb_n.norm())) << tr.name() << " t=" << t;
    }
    EXPECT_NEAR((sp.heading_rad - sm.heading_rad) / (2 * h), s.yaw_rate_radps, 1e-6) << tr.name() << " t=" << t;
    EXPECT_NEAR((sp.yaw_rate_radps - sm.yaw_rate_radps) / (2 * h), s.yaw_accel_radps2, 1e-4) << tr.name();
    EXPECT_NEAR((sp.pitch_rad - sm.pitch_rad) / (2 * h), s.pitch_rate_radps, 1e-4) << tr.name() << " t=" << t;
    // Still means at rest.
    if (s.still) {
      EXPECT_LT(s.v_nb_n.norm(), 2e-3) << tr.name() << " t=" << t;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

}  // namespace

TEST(Trajectory, EveryNamedScenarioIsKinematicallyConsistent) {
  for (const std::string& name : scenario_names()) {
    if (name == "walk") continue;
    const auto tr = make_named(name);
    SCOPED_TRACE(name);
    check_consistency(*tr);
  }
}

TEST(Trajectory, WalkIsConsistentAwayFromHeelStrike) {
  WalkParams p;
  const auto tr = make_walk(p);
  // The heel-strike acceleration starts with a jump at each swing -> stance transition.
  check_consistency(*tr, p.stride_period_s, p.preroll_s + p.stride_period_s * (1.0 - p.stance_fraction));
  const TruthState end = tr->at(tr->duration_s());
  EXPECT_NEAR(end.p_nb_n.x(), p.steps * p.stride_m, 1e-9);
  EXPECT_NEAR(end.p_nb_n.y(), 0.0, 1e-9);
  // Stance (after the transient) is still, swing is not; the foot lifts.
  const double swing = p.stride_period_s * (1.0 - p.stance_fraction);
  const TruthState mid_swing = tr->at(p.preroll_s + 3 * p.stride_period_s + 0.5 * swing);
  EXPECT_FALSE(mid_swing.still);
  EXPECT_NEAR(mid_swing.p_nb_n.z(), -p.lift_m, 1e-9);
  EXPECT_GT(mid_swing.v_nb_n.x(), 1.0);
  const TruthState stance = tr->at(p.preroll_s + 3 * p.stride_period_s + swing + 0.3);
  EXPECT_TRUE(stance.still);
  EXPECT_LT(stance.v_nb_n.norm(), 1e-6);
  // Heel strike: a large vertical acceleration right after landing.
  double peak = 0.0;
  for (double t = 0.0; t < 0.05; t += 1e-4)
    peak = std::max(peak, std::fabs(tr->at(p.preroll_s + 3 * p.stride_period_s + swing + t).a_nb_n.z()));
  EXPECT_GT(peak, 0.7 * p.heel_strike_mps2);
  EXPECT_LT(peak, 1.3 * p.heel_strike_mps2);
}

TEST(Trajectory, EndStatesMatchTheReportTests) {
  const auto sq = make_named("square");
  const TruthState e = sq->at(sq->duration_s() + 1.0);
  EXPECT_NEAR(e.p_nb_n.norm(), 0.0, 1e-12) << "the 0.91 m square closes";
  // Visits the corners (report Figure 40: -Y first, then +X).
  double min_y = 0.0, max_x = 0.0;
  for (double t = 0; t < sq->duration_s(); t += 0.05) {
    min_y = std::min(min_y, sq->at(t).p_nb_n.y());
    max_x = std::max(max_x, sq->at(t).p_nb_n.x());
  }
  EXPECT_NEAR(min_y, -0.91, 2e-3);
  EXPECT_NEAR(max_x, 0.91, 2e-3);

  const auto sqt = make_named("square-turning");
  EXPECT_NEAR(sqt->at(sqt->duration_s()).p_nb_n.norm(), 0.0, 1e-12);
  EXPECT_NEAR(sqt->at(sqt->duration_s()).heading_rad, 2 * units::kPi, 1e-12);

  EXPECT_NEAR(make_named("rotary")->at(1e9).heading_rad, units::deg_to_rad(90.0), 1e-12);
  EXPECT_NEAR(make_named("rotary-minus")->at(1e9).heading_rad, units::deg_to_rad(-90.0), 1e-12);
  EXPECT_NEAR(make_named("rotary-back")->at(1e9).heading_rad, 0.0, 1e-12);
  // The rotary stage cruises at exactly 2 deg/s.
  const auto rot = make_named("rotary");
  EXPECT_NEAR(rot->at(20.0 + 20.0).yaw_rate_radps, units::dps_to_radps(2.0), 1e-12);

  EXPECT_NEAR(make_named("cart-x")->at(1e9).p_nb_n.x(), 1.0, 1e-12);
  EXPECT_NEAR(make_named("cart-minus-x")->at(1e9).p_nb_n.x(), -1.0, 1e-12);
  EXPECT_NEAR(make_named("cart-y")->at(1e9).p_nb_n.y(), 1.0, 1e-12);
  EXPECT_NEAR(make_named("cart-minus-y")->at(1e9).p_nb_n.y(), -1.0, 1e-12);
  const TruthState xy = make_named("cart-xy")->at(1e9);
  EXPECT_NEAR(xy.p_nb_n.x(), 0.91, 1e-12);
  EXPECT_NEAR(xy.p_nb_n.y(), -0.91, 1e-12);
}

TEST(Trajectory, PrerollIsStillAndLongEnoughForCalibration) {
  for (const std::string& name : scenario_names()) {
    const auto tr = make_named(name);
    for (double t = 0.0; t < 2 * 50 * 0.165; t += 0.165) {
      const TruthState s = tr->at(t);
      ASSERT_TRUE(s.still) << name << " t=" << t;
      ASSERT_EQ(s.v_nb_n.norm(), 0.0) << name;
      ASSERT_EQ(s.a_nb_n.norm(), 0.0) << name;
      ASSERT_EQ(s.yaw_rate_radps, 0.0) << name;
    }
  }
  // The pre-roll is a parameter.
  const auto short_pre = make_named("cart-x", 2.0);
  EXPECT_FALSE(short_pre->at(3.0).still);
}

TEST(Trajectory, CartMovesAboutOneMetreInAboutTenSecondsWithRealisticAcceleration) {
  const auto tr = make_named("cart-x");
  double peak_a = 0.0;
  for (double t = 20.0; t < 30.0; t += 0.01) peak_a = std::max(peak_a, std::fabs(tr->at(t).a_nb_n.x()));
  // Ramps of 1.5 s to 1/8.5 m/s plus the vibration: a fraction of a m/s^2, not an impulse.
  EXPECT_GT(peak_a, 0.1);
  EXPECT_LT(peak_a, 0.5);
  EXPECT_FALSE(tr->at(25.0).still);
  EXPECT_TRUE(tr->at(30.5).still);
}

TEST(Trajectory, BadParametersThrow) {
  RotaryParams r;
  r.rate_radps = units::dps_to_radps(5.0);
  EXPECT_THROW(make_rotary(r), std::invalid_argument);  // SR50 maximum 4 deg/s
  CartParams c;
  c.distance_m = 2.5;
  EXPECT_THROW(make_cart(c), std::invalid_argument);  // 227 cm track
  EXPECT_THROW(make_script({Segment::move(1.0, 0.0, 2.0, 1.5)}), std::invalid_argument);  // ramp > T/2
  EXPECT_THROW(make_script({Segment::wait(-1.0)}), std::invalid_argument);
  EXPECT_THROW(make_script({Segment::turn(1.0, 0.0)}), std::invalid_argument);
  EXPECT_THROW(make_script({Segment::move(std::nan(""), 0.0, 2.0)}), std::invalid_argument);
  EXPECT_THROW(make_named("nope"), std::invalid_argument);
}
