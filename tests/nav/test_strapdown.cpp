// 3-D strapdown: motions with known answers (rest, rotation in place about a tilted axis, straight-line
// acceleration, a clockwise turn), increments against rates, coning correction, alignment.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "memsnav/nav/strapdown.hpp"
#include "memsnav/core/units.hpp"
#include "nav_test_util.hpp"

using namespace memsnav;
using namespace memsnav::nav::ins;

namespace {
using memsnav::test::imu_sample;

using memsnav::units::kStandardGravity;
using memsnav::units::kPi;

// Rotation in place at constant rate w_b (rad/s) from q0: R_nb(t) = R0 exp(t [w x]); the accelerometer
// reads f_b = -R_bn g_n. Returns the state after `seconds` at `rate_hz`.
InsState spin(const Eigen::Quaterniond& q0, const Eigen::Vector3d& w_b, double seconds, double rate_hz,
              bool increments) {
  InsState x;
  x.q_nb = q0;
  IncrementBuilder b;
  const auto n = static_cast<int>(seconds * rate_hz);
  for (int k = 0; k <= n; ++k) {
    const double t = k / rate_hz;
    const Eigen::Quaterniond q_true = q0 * rotation_vector_to_quaternion(w_b * t);
    const Eigen::Vector3d f_b = -(q_true.conjugate() * gravity_n(kStandardGravity));
    auto s = imu_sample(static_cast<std::int64_t>(std::llround(t * 1e9)), w_b, f_b);
    if (increments && k > 0) {
      // Exact increments of the interval: angle w dt; velocity the integral of f_b over it (Simpson).
      const double t0 = (k - 1) / rate_hz, tm = t0 + 0.5 / rate_hz;
      const auto fb = [&](double tt) { return Eigen::Vector3d(-((q0 * rotation_vector_to_quaternion(w_b * tt)).conjugate() * gravity_n(kStandardGravity))); };
      s.dtheta_b = w_b / rate_hz;
      s.dv_b = (fb(t0) + 4.0 * fb(tm) + fb(t)) / 6.0 / rate_hz;
    }
    if (const auto inc = b.push(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())) strapdown_step(x, *inc, kStandardGravity);
  }
  return x;
}

}  // namespace

TEST(Strapdown, LevelAtRestStaysPut) {
  const auto x = spin(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), 60.0, 100.0, false);
  EXPECT_LT(x.p_nb_n.norm(), 1e-9);
  EXPECT_LT(x.v_nb_n.norm(), 1e-10);
}

TEST(Strapdown, RotationInPlaceAboutATiltedAxisStaysPut) {
  // 1 rad/s about a tilted axis for 10 s (1.6 turns), 200 Hz: gravity must be cancelled in every
  // attitude. Both paths leave millimetres after 10 s: the residual of the second-order rotation
  // compensation is dt^3/12 w x (w x f) per step (Savage), the same order as the trapezoid's.
  const Eigen::Quaterniond q0 = quaternion_from_euler(0.3, -0.2, 1.0);
  const Eigen::Vector3d w(0.6, -0.5, 0.62);
  const auto rates = spin(q0, w, 10.0, 200.0, false);
  const auto incs = spin(q0, w, 10.0, 200.0, true);
  EXPECT_LT(rates.p_nb_n.norm(), 5e-3);
  EXPECT_LT(incs.p_nb_n.norm(), 5e-3);
  const Eigen::Quaterniond q_true = q0 * rotation_vector_to_quaternion(w * 10.0);
  EXPECT_LT(q_true.angularDistance(incs.q_nb), 1e-9);
}

TEST(Strapdown, StraightLineAccelerationPitchedUnit) {
  // Pitched 0.2 rad, accelerating 1 m/s^2 along n x for 5 s: x = a t^2 / 2 = 12.5 m, exact (trapezoid).
  const Eigen::Quaterniond q = quaternion_from_euler(0.0, 0.2, 0.0);
  const Eigen::Vector3d a_n(1.0, 0.0, 0.0);
  const Eigen::Vector3d f_b = q.conjugate() * (a_n - gravity_n(kStandardGravity));
  InsState x;
  x.q_nb = q;
  IncrementBuilder b;
  for (int k = 0; k <= 500; ++k)
    if (const auto inc = b.push(imu_sample(k * 10'000'000LL, Eigen::Vector3d::Zero(), f_b), Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Zero()))
      strapdown_step(x, *inc, kStandardGravity);
  EXPECT_NEAR(x.p_nb_n.x(), 12.5, 1e-9);
  EXPECT_NEAR(x.v_nb_n.x(), 5.0, 1e-10);
  EXPECT_NEAR(x.p_nb_n.z(), 0.0, 1e-9);
}

TEST(Strapdown, ClockwiseTurnIsPositiveYawAndBiasIsRemoved) {
  // +0.5 rad/s about z down for 2 s (clockwise from above) with a 0.01 rad/s gyro bias that the
  // builder removes: yaw = +1 rad.
  InsState x;
  IncrementBuilder b;
  const Eigen::Vector3d bias(0.0, 0.0, 0.01);
  for (int k = 0; k <= 200; ++k)
    if (const auto inc = b.push(imu_sample(k * 10'000'000LL, Eigen::Vector3d(0, 0, 0.5) + bias, Eigen::Vector3d(0, 0, -kStandardGravity)),
                                Eigen::Vector3d::Zero(), bias))
      strapdown_step(x, *inc, kStandardGravity);
  EXPECT_NEAR(yaw_of(x.q_nb), 1.0, 1e-12);
  EXPECT_NEAR(yaw_of(quaternion_from_euler(0.1, -0.3, -2.0)), -2.0, 1e-12);
}

TEST(Strapdown, ConingCorrectionReducesAttitudeError) {
  // Classic coning: w(t) = (a W cos Wt, a W sin Wt, 0) plus the z term that makes the exact attitude
  // known; with exact angle increments the two-sample correction must beat the uncorrected sum.
  const double a = 0.05, W = 2.0 * kPi * 5.0, rate = 200.0, T = 5.0;
  // Exact attitude of the coning motion: q(t) = qz(Wt) * qx... use the rotation-vector integral numerically.
  auto exact = [&](double t) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    const int n = 20000;
    const double h = t / n;
    for (int i = 0; i < n; ++i) {
      const double tm = (i + 0.5) * h;
      q = q * rotation_vector_to_quaternion(Eigen::Vector3d(a * W * std::cos(W * tm), a * W * std::sin(W * tm), 0.0) * h);
    }
    return q;
  };
  InsState x;
  IncrementBuilder b;
  Eigen::Quaterniond plain = Eigen::Quaterniond::Identity();
  const int n = static_cast<int>(T * rate);
  for (int k = 0; k <= n; ++k) {
    const double t1 = k / rate, t0 = (k - 1) / rate;
    auto s = imu_sample(static_cast<std::int64_t>(std::llround(t1 * 1e9)), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kStandardGravity));
    if (k > 0) {
      const Eigen::Vector3d dth(a * (std::sin(W * t1) - std::sin(W * t0)), -a * (std::cos(W * t1) - std::cos(W * t0)), 0.0);
      s.dtheta_b = dth;
      s.dv_b = Eigen::Vector3d(0, 0, -kStandardGravity / rate);
      plain = plain * rotation_vector_to_quaternion(dth);
    }
    if (const auto inc = b.push(s, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())) strapdown_step(x, *inc, kStandardGravity);
  }
  const Eigen::Quaterniond q_true = exact(T);
  const double err_corr = q_true.angularDistance(x.q_nb), err_plain = q_true.angularDistance(plain);
  EXPECT_LT(err_corr, 0.5 * err_plain) << err_corr << " vs " << err_plain;
}

TEST(Strapdown, AlignmentRollPitchBiasAndMagnetometerHeading) {
  const double roll = 0.2, pitch = -0.1, yaw = 0.7;
  const Eigen::Quaterniond q = quaternion_from_euler(roll, pitch, yaw);
  const Eigen::Vector3d f_b = -(q.conjugate() * gravity_n(kStandardGravity));
  // Field: north and 60 deg down, in n = NED.
  const Eigen::Vector3d m_n(20e-6, 0.0, 34.6e-6);
  Aligner al(0.5);
  Aligner no_mag(0.5);
  bool done = false;
  for (int k = 0; !done; ++k) {
    auto s = imu_sample(k * 5'000'000LL, Eigen::Vector3d(0.01, -0.02, 0.003), f_b);
    no_mag.push(s);
    s.m_b = q.conjugate() * m_n;
    done = al.push(s);
  }
  const Alignment a = al.result(0.0);
  EXPECT_NEAR(a.roll, roll, 1e-12);
  EXPECT_NEAR(a.pitch, pitch, 1e-12);
  EXPECT_NEAR(a.yaw, yaw, 1e-12);
  EXPECT_TRUE(a.heading_from_magnetometer);
  EXPECT_NEAR(a.gyro_bias_b.y(), -0.02, 1e-15);
  EXPECT_NEAR(a.rate_hz, 200.0, 1e-9);
  const Alignment b = no_mag.result(0.3);
  EXPECT_FALSE(b.heading_from_magnetometer);
  EXPECT_NEAR(b.yaw, 0.3, 1e-15);
  EXPECT_THROW(Aligner(1.0).result(0.0), std::invalid_argument);
}

TEST(Strapdown, AlignmentStopsAtTheFirstMovingSample) {
  Aligner al(1.0);
  int k = 0;
  for (; k < 40; ++k) ASSERT_FALSE(al.push(imu_sample(k * 5'000'000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -kStandardGravity))));
  EXPECT_TRUE(al.push(imu_sample(k * 5'000'000LL, Eigen::Vector3d(0, 1.0, 0), Eigen::Vector3d(0, 0, -kStandardGravity))));
  EXPECT_EQ(al.samples(), 40U);
}

TEST(Strapdown, TimeMustIncrease) {
  IncrementBuilder b;
  b.push(imu_sample(10, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_THROW(b.push(imu_sample(10, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero(),
                      Eigen::Vector3d::Zero()),
               std::invalid_argument);
}
