// Tumble from recordings (static intervals detected, assigned to poses, per-pose statistics), on
// seeded simulated tumbles with handling between poses (1-, 2-, 3-axis, tilted poses, missing and
// duplicated poses, per-pose files) and on the real imu_tk xsens and MPU6050 set-2 recordings (cross-
// checked against the multi-position fit); temperature: the pooled static-interval fit (synthetic
// and the MPU6050 set, whose span is too small) and the gyro's own TEMP-pin path on the src/sim test bed.
#include <gtest/gtest.h>

#include <regex>

#include "cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "memsnav/calib/multi_position.hpp"
#include "memsnav/calib/thermal.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "memsnav/sim/trajectory.hpp"
#include "scratch.hpp"

using namespace memsnav::calib;
namespace fs = std::filesystem;

namespace {

TumbleRecording as_recording(const TumbleSim& s, const std::string& name, const std::string& pose = "") {
  TumbleRecording r;
  r.name = name;
  r.t_s = s.t_s;
  r.acc = s.v;
  r.pose = pose;
  return r;
}

TumbleOptions opts(int axes) {
  TumbleOptions o;
  o.axes = axes;
  o.detect.reference = StaticDetectOptions::Reference::quietest;
  o.detect.min_duration_s = 2.0;
  o.detect.trim_s = 0.5;
  return o;
}

Eigen::Matrix3d truth_M() {
  Eigen::Matrix3d M;
  M << 1.010, 0.012, -0.008, -0.006, 0.985, 0.010, 0.004, -0.011, 1.020;  // V/g
  return M;
}

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const memsnav::InputError& e) {
    return e.what();
  }
  return "";
}

using memsnav::test::CmdResult;
using memsnav::test::run_memsnav;

const fs::path kSharedData = MEMSNAV_SHARED_DATA_DIR;

}  // namespace

TEST(TumbleRecordings, ThreeAxisContinuousWithHandlingRecoversScaleBiasCrossAxis) {
  TumbleSimSpec sp;
  sp.M = truth_M();
  sp.bias = Eigen::Vector3d(2.49, 2.52, 2.47);
  sp.noise = 0.002;
  sp.seed = 11;
  sp.sequence = {"+z", "-x", "+y", "+x", "-z", "-y"};  // not in canonical order
  const TumbleSim s = simulate_tumble(sp);
  const TumbleResult R = tumble_from_recordings({as_recording(s, "sim3.csv")}, opts(3));
  ASSERT_EQ(R.intervals.size(), 6u);  // handling between poses is never called static
  ASSERT_EQ(R.poses.size(), 6u);
  const std::vector<std::string> order = {"+x", "-x", "+y", "-y", "+z", "-z"};
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& q = R.poses[i];
    EXPECT_EQ(q.pose, order[i]);
    // The interval used lies inside the truly static part of that pose.
    const auto k = static_cast<std::size_t>(std::find(sp.sequence.begin(), sp.sequence.end(), q.pose) - sp.sequence.begin());
    EXPECT_GE(q.t_begin_s, s.pose_begin_s[k] - 1e-9) << q.pose;
    EXPECT_LE(q.t_end_s, s.pose_end_s[k] + 1e-9) << q.pose;
    EXPECT_GT(q.t_end_s - q.t_begin_s, 5.0) << q.pose;
    // Standard error of white noise: sigma / sqrt(n) within a factor 2 (batch means, 9 dof).
    const double se = sp.noise / std::sqrt(static_cast<double>(q.samples));
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(q.sem(a), 0.4 * se);
      EXPECT_LT(q.sem(a), 2.0 * se);
    }
  }
  for (int k = 0; k < 3; ++k) {
    const auto& ax = R.axis[static_cast<std::size_t>(k)];
    // +-1 g formula: exact for the diagonal of M and the bias, up to noise.
    EXPECT_NEAR(ax.scale_per_g, sp.M(k, k), 5.0 * ax.scale_se + 1e-5) << k;
    EXPECT_NEAR(ax.bias, sp.bias(k), 5.0 * ax.bias_se + 1e-5) << k;
  }
  ASSERT_TRUE(R.six.has_value());
  EXPECT_LT((R.six->M - sp.M).cwiseAbs().maxCoeff(), 2e-4);
  EXPECT_LT((R.six->bias - sp.bias).cwiseAbs().maxCoeff(), 2e-4);
}

TEST(TumbleRecordings, TiltedPosesTiltCorrectionAndIndependentCheck) {
  TumbleSimSpec sp;
  sp.M = Eigen::Vector3d(1.01, 0.99, 1.02).asDiagonal();
  sp.bias = Eigen::Vector3d(0.02, -0.03, 0.01);
  sp.pose_tilt_deg = 8.0;
  sp.noise = 0.001;
  sp.seed = 5;
  sp.sequence = {"+x", "-x", "+y", "-y", "+z", "-z", "+x", "-y"};  // two repeated poses
  const TumbleSim s = simulate_tumble(sp);
  // Duplicates are an error by default, naming the time ranges.
  const std::string msg = what_of([&] { (void)tumble_from_recordings({as_recording(s, "tilt.csv")}, opts(3)); });
  EXPECT_NE(msg.find("found 2 times"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tilt.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find(" s"), std::string::npos) << msg;
  TumbleOptions o = opts(3);
  o.duplicates = TumbleOptions::Duplicates::aligned;
  const TumbleResult R = tumble_from_recordings({as_recording(s, "tilt.csv")}, o);
  ASSERT_EQ(R.axis_tilt_corrected.size(), 3u);
  const double plain_err = std::abs(R.axis[0].scale_per_g / sp.M(0, 0) - 1.0);
  for (int k = 0; k < 3; ++k) {
    const auto& c = R.axis_tilt_corrected[static_cast<std::size_t>(k)];
    EXPECT_NEAR(c.scale_per_g, sp.M(k, k), 3e-4) << k;  // the plain formula is ~1 - cos(8 deg) ~ 1 % low
    EXPECT_NEAR(c.bias, sp.bias(k), 3e-4) << k;
    EXPECT_LT(R.axis[static_cast<std::size_t>(k)].scale_per_g, sp.M(k, k) * (1.0 - 2e-3)) << k;
  }
  EXPECT_GT(plain_err, 3e-3);
  for (const auto& c : R.checks) EXPECT_NEAR(c.tilt_deg, 8.0, 1.0);
  // The two poses not used are an independent check: the tilt-corrected model gives |a| = 1 g there.
  EXPECT_EQ(R.unused_check.intervals, 2u);
  EXPECT_LT(R.unused_check.rms_g_tilt_corrected, 1e-3);
  EXPECT_GT(R.unused_check.rms_g, R.unused_check.rms_g_tilt_corrected);
}

TEST(TumbleRecordings, MissingPoseIsAClearErrorAndPartialCalibratesTheRest) {
  TumbleSimSpec sp;
  sp.M = truth_M();
  sp.bias = Eigen::Vector3d(2.49, 2.52, 2.47);
  sp.sequence = {"+x", "-x", "+y", "+z", "-z"};
  sp.seed = 3;
  const TumbleSim s = simulate_tumble(sp);
  const std::string msg = what_of([&] { (void)tumble_from_recordings({as_recording(s, "nominus_y.csv")}, opts(3)); });
  EXPECT_NE(msg.find("-y missing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nominus_y.csv"), std::string::npos) << msg;
  TumbleOptions o = opts(3);
  o.partial = true;
  const TumbleResult R = tumble_from_recordings({as_recording(s, "nominus_y.csv")}, o);
  ASSERT_EQ(R.undetermined.size(), 1u);
  EXPECT_TRUE(std::isnan(R.axis[1].scale_per_g));
  EXPECT_NEAR(R.axis[0].scale_per_g, sp.M(0, 0), 1e-3);
  EXPECT_NEAR(R.axis[2].bias, sp.bias(2), 1e-3);
  EXPECT_FALSE(R.six.has_value());
}

TEST(TumbleRecordings, OneAndTwoAxisWithZeroGPose) {
  const Eigen::Matrix3d M = truth_M();
  const Eigen::Vector3d b(2.49, 2.52, 2.47);
  {
    TumbleSimSpec sp;
    sp.axes = 1;
    sp.M = M;
    sp.bias = b;
    sp.sequence = {"+x", "0", "-x"};  // "0": z up, gravity on an unmeasured axis
    sp.seed = 21;
    const TumbleResult R = tumble_from_recordings({as_recording(simulate_tumble(sp), "one.csv")}, opts(1));
    ASSERT_EQ(R.axis.size(), 1u);
    EXPECT_NEAR(R.axis[0].scale_per_g, M(0, 0), 5e-4);
    EXPECT_NEAR(R.axis[0].bias, b(0), 5e-4);
    // The 0 g pose reads the bias plus the cross-axis term M(0,2) (gravity along z).
    EXPECT_NEAR(R.axis[0].zero_g_mismatch, M(0, 2), 5e-4);
    EXPECT_GT(R.axis[0].zero_g_mismatch_se, 0.0);
  }
  {
    TumbleSimSpec sp;
    sp.axes = 2;
    sp.M = M;
    sp.bias = b;
    sp.sequence = {"0", "+y", "-x", "-y", "+x"};
    sp.seed = 22;
    const TumbleResult R = tumble_from_recordings({as_recording(simulate_tumble(sp), "two.csv")}, opts(2));
    ASSERT_EQ(R.axis.size(), 2u);
    ASSERT_EQ(R.poses.size(), 5u);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(R.axis[static_cast<std::size_t>(k)].scale_per_g, M(k, k), 5e-4) << k;
      EXPECT_NEAR(R.axis[static_cast<std::size_t>(k)].bias, b(k), 5e-4) << k;
      EXPECT_NEAR(R.axis[static_cast<std::size_t>(k)].zero_g_mismatch, M(k, 2), 5e-4) << k;
    }
    EXPECT_TRUE(R.axis_tilt_corrected.empty());
  }
  // A pose name that a 2-axis unit cannot have.
  TumbleSimSpec sp;
  sp.axes = 2;
  sp.sequence = {"+x"};
  const TumbleSim s = simulate_tumble(sp);
  EXPECT_THROW((void)tumble_from_recordings({as_recording(s, "bad.csv", "+z")}, opts(2)), memsnav::InputError);
}

TEST(TumbleRecordings, PerPoseFilesWithHandlingAtTheStart) {
  // Six files, each: 4 s of handling (picking up, setting down), then the pose held still.
  const Eigen::Matrix3d M = truth_M();
  const Eigen::Vector3d b(2.49, 2.52, 2.47);
  std::mt19937_64 eng(9);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<TumbleRecording> recs;
  const std::vector<std::string> poses = {"+x", "-x", "+y", "-y", "+z", "-z"};
  for (std::size_t p = 0; p < poses.size(); ++p) {
    TumbleSimSpec sp;
    sp.M = M;
    sp.bias = b;
    sp.sequence = {poses[p]};
    sp.init_s = 0.0;
    sp.seed = 100 + p;
    const TumbleSim s = simulate_tumble(sp);
    TumbleRecording r;
    r.name = "pose" + std::to_string(p) + ".csv";
    r.pose = p == 3 ? "" : poses[p];  // one file left to the dominant-axis rule
    for (int i = 0; i < 400; ++i) {
      r.t_s.push_back(0.01 * i);
      r.acc.push_back(b + Eigen::Vector3d(0.4 * nd(eng), 0.4 * nd(eng), 0.4 * nd(eng)));
    }
    for (std::size_t i = 0; i < s.t_s.size(); ++i) {
      r.t_s.push_back(4.0 + s.t_s[i]);
      r.acc.push_back(s.v[i]);
    }
    recs.push_back(r);
  }
  const TumbleResult R = tumble_from_recordings(recs, opts(3));
  ASSERT_EQ(R.poses.size(), 6u);
  for (const auto& q : R.poses) EXPECT_GE(q.t_begin_s, 4.0) << q.pose << " " << q.source;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(R.axis[static_cast<std::size_t>(k)].scale_per_g, M(k, k), 5e-4);
  EXPECT_TRUE(R.notes.empty());
  // A file named with the wrong pose: the pose it duplicates is an error naming both files...
  recs[0].pose = "-x";
  const std::string msg = what_of([&] { (void)tumble_from_recordings(recs, opts(3)); });
  EXPECT_NE(msg.find("-x found 2 times"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pose0.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pose1.csv"), std::string::npos) << msg;
  // ...and the disagreement with the readings is noted.
  recs.erase(recs.begin() + 1);
  TumbleOptions o = opts(3);
  o.partial = true;
  const TumbleResult W = tumble_from_recordings(recs, o);
  ASSERT_EQ(W.notes.size(), 1u);
  EXPECT_NE(W.notes[0].find("named pose -x but the readings look like +x"), std::string::npos) << W.notes[0];
}

TEST(TumbleRecordings, XsensTumbleAgreesWithMultiPosition) {
  const auto rec = memsnav::io::read_imu_tk(kSharedData / "imu_tk-xsens" / "xsens_acc.mat", "");
  TumbleOptions o = opts(3);
  o.duplicates = TumbleOptions::Duplicates::aligned;
  const TumbleResult R = tumble_from_recordings({{"xsens_acc.mat", rec.t_s, rec.acc, ""}}, o);
  EXPECT_EQ(R.intervals.size(), 37u);  // initial 51 s + 36 poses at 2 s minimum
  ASSERT_EQ(R.axis_tilt_corrected.size(), 3u);
  MultiPositionOptions mo;
  mo.gravity_mps2 = 9.81744;
  mo.acc_init_bias_set = true;
  mo.acc_init_bias = Eigen::Vector3d::Constant(32768.0);
  mo.fit_gyro = false;
  const MultiPositionResult mp = calibrate_multi_position(rec.t_s, rec.acc, {}, mo);
  for (int k = 0; k < 3; ++k) {
    const auto& c = R.axis_tilt_corrected[static_cast<std::size_t>(k)];
    const double K = 9.81744 / c.scale_per_g;  // m/s^2 per count
    std::printf("xsens axis %d: tumble K %.7g (plain %.7g) vs multi-position %.7g (%.3f %%), b %.2f vs %.2f counts\n", k, K,
                9.81744 / R.axis[static_cast<std::size_t>(k)].scale_per_g, mp.acc.model.K(k),
                100.0 * (K / mp.acc.model.K(k) - 1.0), c.bias, mp.acc.model.b(k));
    EXPECT_NEAR(K / mp.acc.model.K(k), 1.0, 3e-3) << k;  // measured 0.007 %, 0.003 %, 0.19 %
    EXPECT_NEAR(c.bias, mp.acc.model.b(k), 10.0) << k;   // measured 0.2, 1.9, 7.4 counts
  }
  // The plain +-1 g formula on hand-held poses is off by the tilt (x: +x pose 15.7 deg off, 2 % error).
  EXPECT_GT(std::abs(9.81744 / R.axis[0].scale_per_g / mp.acc.model.K(0) - 1.0), 0.01);
  EXPECT_LT(R.unused_check.rms_g_tilt_corrected, 0.006);  // measured 3.9 mg on 31 unused intervals
}

TEST(TumbleRecordings, Mpu6050SetHasNoPlusXPose) {
  std::vector<TumbleRecording> recs;
  for (const char* d : {"unmoved-with-x-pointing-forward", "unmoved-with-z-pointing-front-and-x-up",
                        "unmoved-with-z-pointing-front-and-y-down", "full-sphere"}) {
    const auto r = memsnav::io::read_mpu6050(kSharedData / "mpu6050-set2" / d / "mpu6050.csv");
    recs.push_back({std::string(d), r.t_s, r.acc, ""});
  }
  TumbleOptions o = opts(3);
  o.nominal_bias = Eigen::Vector3d::Zero();  // readings in g
  o.nominal_scale_per_g = Eigen::Vector3d::Ones();
  o.duplicates = TumbleOptions::Duplicates::aligned;
  const std::string msg = what_of([&] { (void)tumble_from_recordings(recs, o); });
  EXPECT_NE(msg.find("+x missing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("full-sphere"), std::string::npos) << msg;
  o.partial = true;
  const TumbleResult R = tumble_from_recordings(recs, o);
  ASSERT_EQ(R.undetermined.size(), 1u);
  // y and z have both signs: SF near 1 g/g (measured 0.9978, 1.0085), bias a few 10 mg.
  EXPECT_NEAR(R.axis[1].scale_per_g, 1.0, 0.03);
  EXPECT_NEAR(R.axis[2].scale_per_g, 1.0, 0.03);
  EXPECT_LT(std::abs(R.axis[1].bias), 0.05);
  EXPECT_LT(std::abs(R.axis[2].bias), 0.05);
}

TEST(ThermalPooled, RecoversSlopeWithHonestStandardError) {
  // Twelve "recordings" at 0..40 degC: bias 0.30 + 0.05 (T - 293) dps, turn-on scatter 0.02 dps.
  std::mt19937_64 eng(4);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<ThermalPoint> pts;
  for (int i = 0; i < 12; ++i) {
    const double T = 273.15 + 40.0 * i / 11.0;
    pts.push_back({"f" + std::to_string(i), 0.0, 60.0, 6000, T, 0.30 + 0.05 * (T - 293.0) + 0.02 * nd(eng), 0.002});
  }
  const ThermalPointFit f = fit_thermal_points(pts, 1, 5.0);
  EXPECT_TRUE(f.determined) << f.verdict;
  EXPECT_NEAR(f.coeffs(1), 0.05, 4.0 * f.coeff_se(1));
  // SE of a slope: sigma / sqrt(sum (T - Tm)^2) = 0.02 / sqrt(12 * var(T)) ~ 0.00044 dps/K.
  EXPECT_GT(f.coeff_se(1), 0.0002);
  EXPECT_LT(f.coeff_se(1), 0.0009);
  EXPECT_LT(f.rms_after, 0.03);
  EXPECT_GT(f.rms_before, 10.0 * f.rms_after);
  EXPECT_NEAR(f.bias_at(293.0), 0.30, 0.03);
  // Narrow span: not determined, with the span and the standard error stated.
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i].T_K = 298.0 + 0.05 * static_cast<double>(i);
  const ThermalPointFit g = fit_thermal_points(pts, 1, 5.0);
  EXPECT_FALSE(g.determined);
  EXPECT_NE(g.verdict.find("NOT determined"), std::string::npos) << g.verdict;
  EXPECT_NE(g.verdict.find("span 0.55 K"), std::string::npos) << g.verdict;
  EXPECT_TRUE(std::isfinite(g.coeff_se(1)));
  EXPECT_GT(g.coeff_se(1), 10.0 * f.coeff_se(1));
  // Too few points for the order; NaN.
  EXPECT_THROW((void)fit_thermal_points({pts[0], pts[1]}, 2, 5.0), memsnav::InputError);
  pts[3].y = std::nan("");
  EXPECT_THROW((void)fit_thermal_points(pts, 1, 5.0), memsnav::InputError);
}

TEST(ThermalPooled, Mpu6050SetSpanIsTooSmallCli) {
  const fs::path d = kSharedData / "mpu6050-set2";
  std::string files;
  for (const char* e : {"unmoved-with-x-pointing-forward", "unmoved-with-x-pointing-forward-10min",
                        "unmoved-with-z-pointing-front-and-x-up", "unmoved-with-z-pointing-front-and-y-down",
                        "rotate-ccw-around-z-pointing-up"})
    files += " " + (d / e / "mpu6050.csv").string();
  const CmdResult r = run_memsnav("calib thermal" + files + " --col gyro_x_dps,gyro_z_dps --temp-col temp_C --temp-unit degC --order 1");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("NOT DETERMINED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("temperature span 0.506 K"), std::string::npos) << r.out;  // 24.895 .. 25.401 degC
  EXPECT_NE(r.out.find("standard error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gyro_x_dps per K"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("c1 ="), std::string::npos) << r.out;  // no coefficient presented as a result
}

TEST(ThermalSim, GyroOwnTemperaturePinOnTheSimulatedTestBed) {
  // Report 4.5.3: the ADXRS150 TEMP output through the ADC (gyro_temp_counts) as the thermometer.
  const auto cfg = memsnav::io::load_testbed("testbed-2007");
  ASSERT_TRUE(cfg.gyroscope.temperature_sensor.has_value());
  memsnav::sim::SimConfig sc;
  sc.switches = memsnav::sim::ErrorSwitches::none();
  for (const char* n : {"white_noise", "output_filter", "unit_bias", "temperature", "adc_quantisation", "adc_clipping"})
    ASSERT_TRUE(sc.switches.set(n, true));
  sc.params.temperature.ambient_K = 273.15;
  sc.params.temperature.ambient_ramp_K_per_s = 0.02;  // 0 -> 40 degC (+3 K warm-up) over 2000 s
  sc.seed = 3;
  sc.duration_s = 2000.0;
  memsnav::sim::TestBedSimulator sim(cfg, std::shared_ptr<const memsnav::sim::Trajectory>(memsnav::sim::make_stationary(2000.0)), sc);
  const std::size_t ig = *sim.layout().find("gyro_z_counts"), iT = *sim.layout().find("gyro_temp_counts");
  const double vpc = cfg.adc.vref_V / (std::pow(2.0, cfg.adc.bits) - 1.0);
  std::vector<double> T, u, y, Ttrue;
  memsnav::Frame f;
  while (sim.next(f)) {
    T.push_back(temperature_from_volts(*cfg.gyroscope.temperature_sensor, f.value[iT] * vpc));
    Ttrue.push_back(sim.temperature_K());
    u.push_back(0.0);
    y.push_back(f.value[ig]);
  }
  ASSERT_GT(T.size(), 10000u);
  const double truth = sim.unit().gyro.zero_tempco_V_per_K / vpc;  // counts/K
  ASSERT_GT(std::abs(truth), 0.1);  // this unit (seed 3) has a tempco worth measuring: 0.41 counts/K
  ThermalOptions o;
  o.bias_order = 1;
  const ThermalFit fit = fit_thermal(T, u, y, o);
  EXPECT_GT(fit.T_max_K - fit.T_min_K, 35.0);
  const double slope = fit.bias_coeffs(1) / fit.T_half_K;
  EXPECT_NEAR(slope, truth, 0.02 * std::abs(truth)) << "fitted " << slope << " truth " << truth;
  EXPECT_LT(fit.rms_after, 0.2 * fit.rms_before);
  // Compensated output is flat: the first and last 500 samples agree to well under a count.
  double a0 = 0.0, a1 = 0.0;
  for (std::size_t i = 0; i < 500; ++i) {
    a0 += y[i] - fit.bias_at(T[i]);
    a1 += y[y.size() - 1 - i] - fit.bias_at(T[y.size() - 1 - i]);
  }
  EXPECT_LT(std::abs(a0 - a1) / 500.0, 0.3);
  // The TEMP pin reading tracks the die temperature to the ADC step (5 V / 1023 / 8.4 mV/K = 0.58 K).
  double worst = 0.0;
  for (std::size_t i = 0; i < T.size(); ++i) worst = std::max(worst, std::abs(T[i] - Ttrue[i]));
  EXPECT_LT(worst, 1.2);
}

TEST(TumbleCli, SimulatedTumbleEndToEnd) {
  const memsnav::test::ScratchDir scratch("calib-tumble");
  const fs::path& d = scratch.path();
  const std::string f = (d / "tumble.csv").string();
  ASSERT_EQ(run_memsnav("calib simulate tumble --out " + f + " --seed 7 --sequence +z,-x,+y,+x,-z,-y").rc, 0);
  const CmdResult r = run_memsnav("calib tumble --recording " + f + " --acc-cols acc_x_V,acc_y_V,acc_z_V --unit V");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("axis x: SF = 1.01"), std::string::npos) << r.out;  // truth 1.010 V/g
  EXPECT_NE(r.out.find("axis z: SF = 1.02"), std::string::npos) << r.out;  // truth 1.020 V/g
  EXPECT_NE(r.out.find("six-position fit"), std::string::npos) << r.out;
  // Missing pose from the command line: exit 2 and the message names the pose.
  ASSERT_EQ(run_memsnav("calib simulate tumble --out " + f + " --seed 7 --sequence +z,-x,+y,+x,-z").rc, 0);
  const CmdResult m = run_memsnav("calib tumble --recording " + f + " --acc-cols acc_x_V,acc_y_V,acc_z_V");
  EXPECT_EQ(m.rc, 2) << m.out;
  EXPECT_NE(m.out.find("-y missing"), std::string::npos) << m.out;
}

// What memsnav itself writes must calibrate with no option beyond the file: `calib simulate tumble
// --axes 1|2` (default pose sequence, so several 0 g poses) then `calib tumble --recording FILE`.
TEST(TumbleRecordings, OwnOneAndTwoAxisSimulationsCalibrateByDefault) {
  memsnav::test::ScratchDir d("tumble_own");
  for (const int axes : {1, 2}) {
    const std::string f = (d.path() / ("tumble" + std::to_string(axes) + ".csv")).string();
    const auto s = run_memsnav("calib simulate tumble --axes " + std::to_string(axes) + " --out " + f);
    ASSERT_EQ(s.rc, 0) << s.out;
    const auto r = run_memsnav("calib tumble --recording " + f);
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find(std::to_string(axes) + "-axis"), std::string::npos) << r.out;
    // Truth of the simulator's default unit: SF 1.010 (x), 0.985 (y) V/g; bias 2.49, 2.52 V.
    const double sf[] = {1.010, 0.985}, bias[] = {2.49, 2.52};
    for (int k = 0; k < axes; ++k) {
      const std::regex re(std::string("axis ") + "xy"[k] + ": SF = ([0-9.]+) \\+- [0-9.e-]+ V/g .*bias = ([0-9.]+)");
      std::smatch m;
      ASSERT_TRUE(std::regex_search(r.out, m, re)) << r.out;
      EXPECT_NEAR(std::stod(m[1]), sf[k], 1e-3) << r.out;
      EXPECT_NEAR(std::stod(m[2]), bias[k], 1e-3) << r.out;
    }
  }
}
