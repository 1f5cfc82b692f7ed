// Multi-position accelerometer + gyro calibration: synthetic recovery, the imu_tk xsens recording,
// and the clear errors on data that cannot determine the parameters.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <iostream>
#include <filesystem>
#include <fstream>

#include "memsnav/calib/multi_position.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "scratch.hpp"

using namespace memsnav::calib;

namespace {

SyntheticImuSpec truth_spec() {
  SyntheticImuSpec sp;
  sp.acc_truth = acc_model((Eigen::VectorXd(9) << 0.004, -0.009, 0.02, 0.00241, 0.00243, 0.00240, 33120.0,
                            33270.0, 32360.0)
                               .finished());
  sp.gyro_truth = gyro_model((Eigen::VectorXd(9) << 0.006, 0.001, 0.008, -0.05, 0.025, -0.0025, 2.09e-4, 2.10e-4,
                              2.095e-4)
                                 .finished(),
                             Eigen::Vector3d(32777.0, 32460.0, 32512.0));
  return sp;
}

MultiPositionOptions synth_options() {
  MultiPositionOptions o;
  o.gravity_mps2 = 9.81744;
  o.detect.init_interval_s = 25.0;
  o.acc_init_bias_set = true;
  o.acc_init_bias = Eigen::Vector3d::Constant(32768.0);
  o.gyro_init_scale = Eigen::Vector3d::Constant(1.0 / 6258.0);
  return o;
}

}  // namespace

TEST(MultiPosition, RecoversKnownAccelAndGyroModel) {
  const SyntheticImuSpec sp = truth_spec();
  const SyntheticImu sim = simulate_multi_position(sp);
  const MultiPositionResult r = calibrate_multi_position(sim.t_s, sim.acc_raw, sim.gyro_raw, synth_options());
  EXPECT_EQ(r.detection.intervals.size(), sp.poses + 1);
  const auto& a = r.acc.model;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.b(k), sp.acc_truth.b(k), 2.0) << k;                          // counts, of ~4000 per g
    EXPECT_NEAR(a.K(k) / sp.acc_truth.K(k), 1.0, 1e-3) << k;
  }
  EXPECT_LT((a.T - sp.acc_truth.T).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(r.acc.after.rms, 0.005);                                           // m/s^2
  EXPECT_LT(r.acc.after.rms, 0.1 * r.acc.before.rms);
  ASSERT_TRUE(r.has_gyro);
  const auto& gm = r.gyro.model;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(gm.K(k) / sp.gyro_truth.K(k), 1.0, 3e-3) << k;
  EXPECT_LT((gm.T - sp.gyro_truth.T).cwiseAbs().maxCoeff(), 3e-3);
  EXPECT_LT((gm.b - sp.gyro_truth.b).cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT(r.gyro.rms_after_rad, 0.1 * r.gyro.rms_before_rad);
  // Diagnostics: well conditioned, parameter std consistent with the actual errors.
  EXPECT_EQ(r.acc.diagnostics.rank, 9);
  EXPECT_TRUE(std::isfinite(r.acc.diagnostics.condition_number));
  EXPECT_LT(std::abs(a.b(0) - sp.acc_truth.b(0)), 5.0 * r.acc.diagnostics.param_std(6) + 0.05);
  EXPECT_GT(r.acc.coverage.ratio, 0.2);
}

TEST(MultiPosition, TooFewPosesGivesClearError) {
  SyntheticImuSpec sp = truth_spec();
  sp.poses = 5;
  const SyntheticImu sim = simulate_multi_position(sp);
  try {
    (void)calibrate_multi_position(sim.t_s, sim.acc_raw, sim.gyro_raw, synth_options());
    FAIL() << "expected InputError";
  } catch (const memsnav::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not enough static poses"), std::string::npos) << m;
    EXPECT_NE(m.find("found 6"), std::string::npos) << m;
    EXPECT_NE(m.find("pointing up and down"), std::string::npos) << m;
  }
}

TEST(MultiPosition, PosesAboutOneAxisGiveCoverageError) {
  // 20 poses rotated only about the sensor x axis: gravity directions lie in the y-z plane.
  SyntheticImuSpec sp = truth_spec();
  const double g = sp.gravity_mps2;
  const Eigen::Matrix3d Ainv = (sp.acc_truth.T * sp.acc_truth.K.asDiagonal()).inverse();
  std::vector<double> t;
  std::vector<Eigen::Vector3d> acc;
  double tt = 0.0;
  auto add = [&](const Eigen::Vector3d& f, std::size_t n, double wiggle) {
    for (std::size_t i = 0; i < n; ++i, tt += 0.01) {
      t.push_back(tt);
      acc.push_back(Ainv * f + sp.acc_truth.b +
                    Eigen::Vector3d::Constant(wiggle * std::sin(static_cast<double>(i)) + std::cos(3.0 * tt)));
    }
  };
  add(Eigen::Vector3d(0, 0, -g), 2600, 0.0);
  for (int p = 1; p <= 20; ++p) {
    add(Eigen::Vector3d(0, 0, 0), 100, 400.0);  // motion (large variance)
    const double a = p * 0.3;
    add(Eigen::Vector3d(0, g * std::sin(a), -g * std::cos(a)), 300, 0.0);
  }
  MultiPositionOptions o = synth_options();
  o.fit_gyro = false;
  try {
    (void)calibrate_multi_position(t, acc, {}, o);
    FAIL() << "expected InputError";
  } catch (const memsnav::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("do not span 3-D"), std::string::npos) << m;
  }
}

TEST(MultiPosition, ConstantInitialIntervalIsAnInputError) {
  std::vector<double> t(6000);
  std::vector<Eigen::Vector3d> acc(6000, Eigen::Vector3d(1, 2, 3));
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.01 * static_cast<double>(i);
  EXPECT_THROW((void)detect_static_intervals(t, acc, {}), memsnav::InputError);
}

class XsensData : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path d = std::filesystem::path(MEMSNAV_SHARED_DATA_DIR) / "imu_tk-xsens";
    rec_ = new memsnav::io::ImuRecording(memsnav::io::read_imu_tk(d / "xsens_acc.mat", d / "xsens_gyro.mat"));
    MultiPositionOptions o;
    o.gravity_mps2 = 9.81744;
    o.detect.init_interval_s = 50.0;
    o.acc_init_bias_set = true;
    o.acc_init_bias = Eigen::Vector3d::Constant(32768.0);
    o.gyro_init_scale = Eigen::Vector3d::Constant(1.0 / 6258.0);
    res_ = new MultiPositionResult(calibrate_multi_position(rec_->t_s, rec_->acc, rec_->gyro, o));
  }
  static void TearDownTestSuite() {
    delete res_;
    delete rec_;
  }
  static memsnav::io::ImuRecording* rec_;
  static MultiPositionResult* res_;
};
memsnav::io::ImuRecording* XsensData::rec_ = nullptr;
MultiPositionResult* XsensData::res_ = nullptr;

TEST_F(XsensData, GravityNormResidualDropsAndIsSmall) {
  const auto& a = res_->acc;
  RecordProperty("poses", static_cast<int>(a.poses.size()));
  std::printf("xsens: %zu poses; before mean %.4f rms %.4f max %.4f; after mean %.5f rms %.5f max %.5f m/s^2\n",
              a.poses.size(), a.before.mean_abs, a.before.rms, a.before.max_abs, a.after.mean_abs, a.after.rms,
              a.after.max_abs);
  std::printf("xsens: K %.6g %.6g %.6g b %.2f %.2f %.2f T01 %.5f T02 %.5f T12 %.5f\n", a.model.K(0), a.model.K(1),
              a.model.K(2), a.model.b(0), a.model.b(1), a.model.b(2), a.model.T(0, 1), a.model.T(0, 2),
              a.model.T(1, 2));
  if (res_->has_gyro) {
    const auto& g = res_->gyro;
    std::printf("xsens gyro: rms before %.4f after %.4f deg; K %.6g %.6g %.6g b %.1f %.1f %.1f\n",
                g.rms_before_rad * 57.2958, g.rms_after_rad * 57.2958, g.model.K(0), g.model.K(1), g.model.K(2),
                g.model.b(0), g.model.b(1), g.model.b(2));
    std::cout << "T_g\n" << g.model.T << "\n";
  }
  EXPECT_GE(a.poses.size(), 30u);
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_LT(a.after.rms, 0.003);  // measured 0.00098 m/s^2 (imu_tk result: 0.00112)
  EXPECT_LT(a.after.max_abs, 0.006);  // measured 0.00211
}

TEST_F(XsensData, AgreesWithThirdPartyImuTkResult) {
  const std::filesystem::path d = std::filesystem::path(MEMSNAV_SHARED_DATA_DIR) / "imu_tk-xsens";
  const TriadModel ta = memsnav::io::read_imu_tk_calib(d / "ouabout_result_test_imu_acc.calib");
  const TriadModel tg = memsnav::io::read_imu_tk_calib(d / "ouabout_result_test_imu_gyro.calib");
  const auto& a = res_->acc.model;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.K(k) / ta.K(k), 1.0, 1e-3) << k;
    EXPECT_NEAR(a.b(k), ta.b(k), 3.0) << k;  // counts (~4070 counts per g)
  }
  EXPECT_LT((a.T - ta.T).cwiseAbs().maxCoeff(), 2e-3);
  ASSERT_TRUE(res_->has_gyro);
  const auto& g = res_->gyro.model;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.K(k) / tg.K(k), 1.0, 5e-3) << k;
    EXPECT_NEAR(g.b(k), tg.b(k), 1.0) << k;
  }
  EXPECT_LT((g.T - tg.T).cwiseAbs().maxCoeff(), 5e-3);
  // The third-party accelerometer result on our poses: same order of residual as ours.
  std::vector<Eigen::Vector3d> theirs;
  for (const auto& p : res_->acc.poses) theirs.push_back(ta.apply(p.raw_mean));
  const NormStats st = norm_stats(theirs, 9.81744);
  std::printf("xsens third-party acc on our poses: mean %.5f rms %.5f max %.5f m/s^2\n", st.mean_abs, st.rms, st.max_abs);
  EXPECT_LT(res_->acc.after.rms, 1.5 * st.rms + 1e-4);
}

TEST(CalibFile, RoundTripAndBadInput) {
  const memsnav::test::ScratchDir scratch("calib-file");
  const auto& dir = scratch.path();
  TriadModel m = acc_model((Eigen::VectorXd(9) << 0.001, 0.002, 0.003, 0.1, 0.2, 0.3, 1, 2, 3).finished());
  memsnav::io::write_imu_tk_calib(dir / "x.calib", m);
  const TriadModel r = memsnav::io::read_imu_tk_calib(dir / "x.calib");
  EXPECT_LT((r.T - m.T).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.K - m.K).cwiseAbs().maxCoeff(), 1e-9);
  {
    std::ofstream o(dir / "bad.calib");
    o << "1 0 0\n0 1 x\n";
  }
  try {
    (void)memsnav::io::read_imu_tk_calib(dir / "bad.calib");
    FAIL();
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
}

TEST(CalibReaders, NonIncreasingTimestampNamesTheLine) {
  const memsnav::test::ScratchDir scratch("calib-readers");
  const auto& dir = scratch.path();
  {
    std::ofstream o(dir / "a.mat");
    o << "0.01 1 2 3\n0.02 1 2 3\n0.02 1 2 3\n";
  }
  try {
    (void)memsnav::io::read_imu_tk(dir / "a.mat", "");
    FAIL();
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_EQ(e.field(), "t_s");
  }
  {
    std::ofstream o(dir / "g.mat");
    o << "0.01 1 2 3\n0.025 1 2 3\n0.03 1 2 3\n";
  }
  {
    std::ofstream o(dir / "a2.mat");
    o << "0.01 1 2 3\n0.02 1 2 3\n0.03 1 2 3\n";
  }
  EXPECT_THROW((void)memsnav::io::read_imu_tk(dir / "a2.mat", dir / "g.mat"), memsnav::InputError);
}
