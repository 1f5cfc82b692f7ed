// Aiding updates: Jacobians against central differences of the measurement model through the error
// injection of ins::apply_update, each update reducing the error of a synthetic case, and the gates.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>

#include "memsnav/nav/aiding.hpp"
#include "memsnav/nav/ins.hpp"
#include "memsnav/nav/strapdown.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav::nav;
using aiding::wrap_angle;

namespace {

using memsnav::units::kPi;

Eigen::Quaterniond ypr(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

ins::InsState state(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  ins::InsState x;
  x.p_nb_n = p;
  x.v_nb_n = Eigen::Vector3d(0.3, -0.2, 0.05);
  x.q_nb = q;
  x.P = ins::ErrorCov::Identity() * 1e-4;
  x.P.block<3, 3>(ins::kPos, ins::kPos) = Eigen::Matrix3d::Identity() * 4.0;
  x.P.block<3, 3>(ins::kAtt, ins::kAtt) = Eigen::Matrix3d::Identity() * 0.1;
  return x;
}

// The nominal state after injecting the error dx, exactly as apply_update does.
ins::InsState inject(ins::InsState x, const ins::ErrorVector& dx) {
  x.p_nb_n += dx.segment<3>(ins::kPos);
  x.v_nb_n += dx.segment<3>(ins::kVel);
  x.q_nb = (ins::rotation_vector_to_quaternion(dx.segment<3>(ins::kAtt)) * x.q_nb).normalized();
  x.b_a += dx.segment<3>(ins::kAccBias);
  x.b_g += dx.segment<3>(ins::kGyroBias);
  return x;
}

using MakeUpdate = std::function<std::optional<ins::Update>(const ins::InsState&)>;

// H = d h / d dx = - d r / d dx (z fixed), by central differences.
void expect_jacobian(const ins::InsState& x, const MakeUpdate& make, double tol) {
  const auto u = make(x);
  ASSERT_TRUE(u.has_value());
  const double eps = 1e-6;
  for (int j = 0; j < ins::kStates; ++j) {
    ins::ErrorVector dx = ins::ErrorVector::Zero();
    dx(j) = eps;
    const auto up = make(inject(x, dx));
    dx(j) = -eps;
    const auto um = make(inject(x, dx));
    ASSERT_TRUE(up && um);
    for (int i = 0; i < u->m; ++i) {
      const double num = -(up->r(i) - um->r(i)) / (2.0 * eps);
      EXPECT_NEAR(u->H(i, j), num, tol) << u->name << " row " << i << " column " << j;
    }
  }
}

// A field like Boulder's: 53 uT, dip 66 deg, horizontal part at azimuth 20 deg in n.
Eigen::Vector3d field_n() {
  const double dip = 66.0 * kPi / 180.0, az = 20.0 * kPi / 180.0, B = 53e-6;
  return B * Eigen::Vector3d(std::cos(dip) * std::cos(az), std::cos(dip) * std::sin(az), std::sin(dip));
}

AidingConfig open_gate() { return AidingConfig{}; }

}  // namespace

TEST(AidingHeading, YawAndWrap) {
  EXPECT_NEAR(ins::yaw_of(ypr(0.7, 0.2, -0.3)), 0.7, 1e-12);
  EXPECT_NEAR(ins::yaw_of(ypr(-2.9, -0.4, 0.5)), -2.9, 1e-12);
  EXPECT_NEAR(wrap_angle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
}

TEST(AidingJacobian, PositionFixWithLeverArm) {
  const ins::InsState x = state({3.0, -2.0, 0.5}, ypr(0.8, 0.3, -0.4));
  PositionFix f;
  f.p_nb_n = {3.5, -1.0, 0.2};
  f.lever_arm_b = {0.1, 0.05, -0.3};
  f.sigma_m = {0.02, 0.02, 0.05};
  expect_jacobian(x, [&](const ins::InsState& s) { return aiding::position_fix_update(s, f, open_gate()); }, 1e-7);
}

TEST(AidingJacobian, VelocityFixWithLeverArmAndGyroBias) {
  ins::InsState x = state({3.0, -2.0, 0.5}, ypr(0.8, 0.3, -0.4));
  x.b_g = {0.01, -0.02, 0.005};
  PositionFix f;
  f.v_nb_n = Eigen::Vector3d(1.2, -0.4, 0.1);
  f.v_sigma_mps = {0.05, 0.05, 0.08};
  f.lever_arm_b = {0.3, -0.2, 0.5};
  const Eigen::Vector3d w(0.4, -1.1, 2.0);  // turning fast: the lever-arm velocity matters
  expect_jacobian(x, [&](const ins::InsState& s) { return aiding::velocity_fix_update(s, f, w, open_gate()); }, 1e-7);
  const auto u = aiding::velocity_fix_update(x, f, w, open_gate());
  ASSERT_TRUE(u);
  const double bg_coupling = u->H.block<3, 3>(0, ins::kGyroBias).norm();
  EXPECT_GT(bg_coupling, 0.1);
  PositionFix none;
  aiding::Verdict v;
  EXPECT_FALSE(aiding::velocity_fix_update(x, none, w, open_gate(), &v));
  EXPECT_EQ(v.gate, aiding::Gate::bad_input);
}

TEST(AidingUpdate, VelocityFixReducesVelocityError) {
  ins::InsState x = state({0, 0, 0}, ypr(0.3, 0.0, 0.0));
  x.P.block<3, 3>(ins::kVel, ins::kVel) = Eigen::Matrix3d::Identity() * 0.25;
  const Eigen::Vector3d v_true(1.0, 0.5, 0.0);
  PositionFix f;
  f.v_nb_n = v_true;
  f.v_sigma_mps = Eigen::Vector3d::Constant(0.02);
  const double before = (x.v_nb_n - v_true).norm();
  const auto u = aiding::velocity_fix_update(x, f, Eigen::Vector3d::Zero(), open_gate());
  ASSERT_TRUE(u);
  ins::apply_update(x, *u);
  EXPECT_LT((x.v_nb_n - v_true).norm(), 0.05 * before);
}

TEST(AidingJacobian, RangeToBeaconWithLeverArm) {
  const ins::InsState x = state({3.0, -2.0, 0.5}, ypr(-1.2, 0.1, 0.6));
  aiding::RangeMeasurement m;
  m.beacon_p_n = {10.0, 4.0, -2.0};
  m.range_m = 11.0;
  m.lever_arm_b = {0.2, -0.1, 0.15};
  expect_jacobian(x, [&](const ins::InsState& s) { return aiding::range_update(s, m, open_gate()); }, 1e-7);
}

TEST(AidingJacobian, MagnetometerHeadingAndHeadingHold) {
  // Tilted so that the roll/pitch columns of the heading Jacobian are not zero.
  const ins::InsState x = state({0.0, 0.0, 0.0}, ypr(2.5, 0.5, -0.35));
  const aiding::MagReference ref = aiding::capture_mag_reference(Eigen::Quaterniond::Identity(), field_n());
  const Eigen::Vector3d m_b = ypr(2.45, 0.5, -0.35).conjugate() * field_n();
  AidingConfig cfg;
  cfg.mag_dip_tolerance_rad = 1.0;  // the perturbed states must not be gated out
  expect_jacobian(x, [&](const ins::InsState& s) { return aiding::magnetometer_heading_update(s, m_b, ref, cfg); },
                  1e-6);
  expect_jacobian(x, [&](const ins::InsState& s) { return aiding::heading_hold_update(s, 2.4, cfg); }, 1e-6);
  const auto u = aiding::heading_hold_update(x, 2.4, cfg);
  ASSERT_TRUE(u);
  EXPECT_GT(std::abs(u->H(0, ins::kAtt)), 0.1);  // the tilt terms are really exercised
  EXPECT_GT(std::abs(u->H(0, ins::kAtt + 1)), 0.1);
}

TEST(AidingUpdate, PositionFixWithLeverArmReducesError) {
  const Eigen::Quaterniond q_true = ypr(0.4, 0.0, 0.0);
  const Eigen::Vector3d p_true(5.0, 1.0, 0.0);
  ins::InsState x = state(p_true + Eigen::Vector3d(1.0, -0.8, 0.3), q_true);
  PositionFix f;
  f.lever_arm_b = {0.0, 0.05, 0.0};
  f.sigma_m = Eigen::Vector3d::Constant(0.01);
  f.p_nb_n = p_true + q_true * f.lever_arm_b;
  const double before = (x.p_nb_n - p_true).norm();
  const auto u = aiding::position_fix_update(x, f, open_gate());
  ASSERT_TRUE(u);
  ins::apply_update(x, *u);
  const double after = (x.p_nb_n - p_true).norm();
  EXPECT_LT(after, 0.02 * before);
  const double pos_var = x.P.block<3, 3>(ins::kPos, ins::kPos).trace();
  // The fix pins the antenna: the IMU keeps the attitude uncertainty (0.1 rad^2) times the 5 cm lever
  // arm on the two axes across it.
  EXPECT_LT(pos_var, 3.0 * 0.01 * 0.01 + 2.0 * 0.05 * 0.05 * 0.1 + 1e-6);
}

TEST(AidingUpdate, LandmarkReducesError) {
  const Eigen::Vector3d p_true(12.0, -3.0, -2.8);  // a landing one floor up
  ins::InsState x = state(p_true + Eigen::Vector3d(-1.5, 0.7, 0.9), Eigen::Quaterniond::Identity());
  aiding::Landmark lm;
  lm.p_n = p_true;
  lm.sigma_m = 0.3;
  const double before = (x.p_nb_n - p_true).norm();
  aiding::Verdict v;
  const auto u = aiding::landmark_update(x, lm, open_gate(), &v);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->name, "landmark");
  EXPECT_EQ(v.gate, aiding::Gate::accepted);
  EXPECT_GT(v.nis, 0.0);
  ins::apply_update(x, *u);
  EXPECT_LT((x.p_nb_n - p_true).norm(), 0.1 * before);
}

TEST(AidingUpdate, RangesToThreeBeaconsReduceError) {
  const Eigen::Vector3d p_true(4.0, 3.0, 0.0);
  ins::InsState x = state(p_true + Eigen::Vector3d(0.8, -0.6, 0.1), Eigen::Quaterniond::Identity());
  const double before = (x.p_nb_n - p_true).norm();
  const std::array<Eigen::Vector3d, 4> beacons{Eigen::Vector3d(0, 0, -3), Eigen::Vector3d(20, 0, -2.5),
                                               Eigen::Vector3d(0, 15, -3.2), Eigen::Vector3d(18, 14, 1.0)};
  for (int pass = 0; pass < 3; ++pass) {  // relinearise, as successive epochs would
    for (const auto& b : beacons) {
      aiding::RangeMeasurement m;
      m.beacon_p_n = b;
      m.range_m = (p_true - b).norm();
      m.sigma_m = 0.05;
      const auto u = aiding::range_update(x, m, open_gate());
      ASSERT_TRUE(u);
      ins::apply_update(x, *u);
    }
  }
  EXPECT_LT((x.p_nb_n - p_true).norm(), 0.05 * before);
}

TEST(AidingUpdate, MagnetometerHeadingReducesHeadingError) {
  const Eigen::Quaterniond q_true = ypr(0.6, 0.15, -0.1);
  const aiding::MagReference ref = aiding::capture_mag_reference(Eigen::Quaterniond::Identity(), field_n());
  EXPECT_NEAR(ref.norm_T, 53e-6, 1e-12);
  EXPECT_NEAR(ref.dip_rad, 66.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(ref.azimuth_n_rad, 20.0 * kPi / 180.0, 1e-12);
  const Eigen::Vector3d m_b = q_true.conjugate() * field_n();
  ins::InsState x = state(Eigen::Vector3d::Zero(), ypr(0.6 + 0.15, 0.15, -0.1));  // 8.6 deg off
  // Roll and pitch known from gravity to 0.01 rad, heading to 0.3 rad: the tilt columns of H (tan(dip)
  // each at 66 deg dip) then take little of the innovation.
  x.P.block<3, 3>(ins::kAtt, ins::kAtt) = Eigen::Vector3d(1e-4, 1e-4, 0.09).asDiagonal();
  const double before = std::abs(wrap_angle(ins::yaw_of(x.q_nb) - ins::yaw_of(q_true)));
  AidingConfig cfg;
  cfg.mag_sigma_rad = 0.01;
  aiding::Verdict v;
  const auto u = aiding::magnetometer_heading_update(x, m_b, ref, cfg, &v);
  ASSERT_TRUE(u);
  EXPECT_NEAR(v.norm_ratio, 1.0, 1e-12);
  EXPECT_NEAR(v.dip_error_rad, 0.0, 1e-12);  // dip needs only roll and pitch, which are right
  EXPECT_NEAR(u->r(0), -0.15, 1e-9);
  EXPECT_NEAR(u->H(0, ins::kAtt + 2), 1.0, 1e-12);
  ins::apply_update(x, *u);
  const double after = std::abs(wrap_angle(ins::yaw_of(x.q_nb) - ins::yaw_of(q_true)));
  EXPECT_LT(after, 0.05 * before);
}

TEST(AidingUpdate, HeadingHoldPullsDriftBackAndIsWrapped) {
  // Held heading near +180 deg, estimate drifted across the wrap to -179 deg.
  const double held = kPi - 0.01;
  ins::InsState x = state(Eigen::Vector3d::Zero(), ypr(-kPi + 0.01, 0.0, 0.0));
  AidingConfig cfg;
  const auto u = aiding::heading_hold_update(x, held, cfg);
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->r(0), -0.02, 1e-12);
  ins::apply_update(x, *u);
  EXPECT_LT(std::abs(wrap_angle(ins::yaw_of(x.q_nb) - held)), 0.02 * 0.01);
}

TEST(AidingGate, DisturbedFieldIsRejectedByNormAndByDip) {
  const Eigen::Quaterniond q = ypr(0.3, 0.05, 0.02);
  const aiding::MagReference ref = aiding::capture_mag_reference(q, q.conjugate() * field_n());
  const ins::InsState x = state(Eigen::Vector3d::Zero(), q);
  AidingConfig cfg;  // defaults: 15 % norm, 0.1 rad dip
  aiding::Verdict v;
  // Near a steel door: the field is 40 % stronger.
  EXPECT_FALSE(aiding::magnetometer_heading_update(x, 1.4 * (q.conjugate() * field_n()), ref, cfg, &v));
  EXPECT_EQ(v.gate, aiding::Gate::field_norm);
  EXPECT_NEAR(v.norm_ratio, 1.4, 1e-12);
  // Same strength, direction pulled 20 deg towards the horizon (a steel beam): the dip gate.
  const double dip = ref.dip_rad - 20.0 * kPi / 180.0;
  const Eigen::Vector3d bent_n = ref.norm_T * Eigen::Vector3d(std::cos(dip) * std::cos(ref.azimuth_n_rad),
                                                             std::cos(dip) * std::sin(ref.azimuth_n_rad), std::sin(dip));
  EXPECT_FALSE(aiding::magnetometer_heading_update(x, q.conjugate() * bent_n, ref, cfg, &v));
  EXPECT_EQ(v.gate, aiding::Gate::field_dip);
  EXPECT_NEAR(v.dip_error_rad, -20.0 * kPi / 180.0, 1e-9);
  // A clean field with a heading offset within the covariance passes.
  EXPECT_TRUE(aiding::magnetometer_heading_update(x, ypr(0.35, 0.05, 0.02).conjugate() * field_n(), ref, cfg, &v));
  EXPECT_EQ(v.gate, aiding::Gate::accepted);
  EXPECT_EQ(aiding::to_string(aiding::Gate::field_dip), "field_dip");
}

TEST(AidingGate, ChiSquareRejectsAnOutlierAndAcceptsAConsistentFix) {
  ins::InsState x = state({0, 0, 0}, Eigen::Quaterniond::Identity());
  x.P.block<3, 3>(ins::kPos, ins::kPos) = Eigen::Matrix3d::Identity() * 0.25;  // 0.5 m
  AidingConfig cfg;
  cfg.gate_chi2 = 16.27;  // 3 degrees of freedom, 99.9 %
  PositionFix f;
  f.sigma_m = Eigen::Vector3d::Constant(0.1);
  f.p_nb_n = {0.4, -0.3, 0.2};
  aiding::Verdict v;
  EXPECT_TRUE(aiding::position_fix_update(x, f, cfg, &v));
  EXPECT_LT(v.nis, cfg.gate_chi2);
  f.p_nb_n = {6.0, 0.0, 0.0};  // a multipath jump
  EXPECT_FALSE(aiding::position_fix_update(x, f, cfg, &v));
  EXPECT_EQ(v.gate, aiding::Gate::chi2);
  EXPECT_NEAR(v.nis, 36.0 / (0.25 + 0.01), 1e-9);
  cfg.gate_chi2 = 0.0;  // off
  EXPECT_TRUE(aiding::position_fix_update(x, f, cfg, &v));
}

TEST(AidingGate, BadInputAndGeometry) {
  const ins::InsState x = state({1, 2, 3}, Eigen::Quaterniond::Identity());
  aiding::Verdict v;
  PositionFix f;
  f.sigma_m = {0.1, 0.0, 0.1};
  EXPECT_FALSE(aiding::position_fix_update(x, f, {}, &v));
  EXPECT_EQ(v.gate, aiding::Gate::bad_input);
  f.sigma_m = Eigen::Vector3d::Constant(0.1);
  f.p_nb_n.x() = std::nan("");
  EXPECT_FALSE(aiding::position_fix_update(x, f, {}, &v));
  EXPECT_EQ(v.gate, aiding::Gate::bad_input);
  aiding::RangeMeasurement m;
  m.beacon_p_n = x.p_nb_n;
  m.range_m = 0.0;
  EXPECT_FALSE(aiding::range_update(x, m, {}, &v));
  EXPECT_EQ(v.gate, aiding::Gate::geometry);
  // Pitched straight up: no heading.
  const ins::InsState up = state({0, 0, 0}, ypr(0.2, kPi / 2.0, 0.0));
  EXPECT_FALSE(aiding::heading_hold_update(up, 0.2, {}, &v));
  EXPECT_EQ(v.gate, aiding::Gate::geometry);
  EXPECT_THROW(aiding::capture_mag_reference(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()),
               std::invalid_argument);
  EXPECT_THROW(aiding::capture_mag_reference(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 5e-5)),
               std::invalid_argument);
}

TEST(AidingGate, PassesGateForUpdatesBuiltElsewhere) {
  ins::InsState x = state({0, 0, 0}, Eigen::Quaterniond::Identity());
  x.P.block<3, 3>(ins::kVel, ins::kVel) = Eigen::Matrix3d::Identity() * 1e-4;
  ins::Update zupt;
  zupt.m = 3;
  zupt.name = "zupt";
  zupt.H.block<3, 3>(0, ins::kVel).setIdentity();
  zupt.R.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-4;
  zupt.r.head<3>() = -x.v_nb_n;  // 0.37 m/s while "still": a false stance decision
  AidingConfig cfg;
  cfg.gate_chi2 = 16.27;
  aiding::Verdict v;
  EXPECT_FALSE(aiding::passes_gate(x, zupt, cfg, &v));
  EXPECT_EQ(v.gate, aiding::Gate::chi2);
  zupt.r.head<3>() = Eigen::Vector3d(0.01, -0.01, 0.005);
  EXPECT_TRUE(aiding::passes_gate(x, zupt, cfg, &v));
}

TEST(AidingHeading, OpenHeadingDecorrelatesAndKeepsPositiveDefinite) {
  ins::InsState x = state({0, 0, 0}, ypr(0.3, 0.0, 0.0));
  x.P(ins::kAtt + 2, ins::kVel) = x.P(ins::kVel, ins::kAtt + 2) = 5e-5;
  aiding::open_heading(x, 1.0);
  EXPECT_DOUBLE_EQ(x.P(ins::kAtt + 2, ins::kAtt + 2), 1.0);
  EXPECT_DOUBLE_EQ(x.P(ins::kAtt + 2, ins::kVel), 0.0);
  EXPECT_DOUBLE_EQ(x.P(ins::kVel, ins::kAtt + 2), 0.0);
  EXPECT_EQ(Eigen::LLT<ins::ErrorCov>(x.P).info(), Eigen::Success);
  EXPECT_THROW(aiding::open_heading(x, 0.0), std::invalid_argument);
}
