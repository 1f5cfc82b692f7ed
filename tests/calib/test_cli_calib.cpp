// `memsnav calib` end to end on the shared data: xsens multi-position with storage and apply, the
// MPU6050 720 deg turn check, and the clear errors where the data cannot determine a model.
#include <gtest/gtest.h>

#include "cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include "scratch.hpp"

namespace fs = std::filesystem;

namespace {

using memsnav::test::CmdResult;
using memsnav::test::run_memsnav;

using memsnav::test::kSharedDataDir;

fs::path scratch() {
  // A fresh folder per call (the tests remove theirs) inside the per-process scratch directory.
  static const memsnav::test::ScratchDir root("cli-calib");
  static int calls = 0;
  const fs::path d = root / ("t" + std::to_string(calls++));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(CliCalib, XsensMultiPositionStoreAndApply) {
  const fs::path d = scratch();
  const std::string x = kSharedDataDir + "/imu_tk-xsens/";
  const CmdResult r = run_memsnav("calib multi-position " + x + "xsens_acc.mat --gyro-file " + x + "xsens_gyro.mat --json --store " +
                    (d / "store").string() + " --serial xsens-test --compare-acc-calib " + x +
                    "ouabout_result_test_imu_acc.calib");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_GE(j["detection"]["static_poses"].get<int>(), 30);
  const double after = j["accelerometer"]["gravity_norm_residual_after"]["rms_mps2"].get<double>();
  const double before = j["accelerometer"]["gravity_norm_residual_before"]["rms_mps2"].get<double>();
  EXPECT_LT(after, 0.003);
  EXPECT_LT(after, before / 100.0);
  EXPECT_LT(j["gyroscope"]["gravity_direction_residual_rms_after_deg"].get<double>(), 1.0);
  EXPECT_LT(j["accelerometer"]["cross_check"]["max_rel_K_difference"].get<double>(), 1e-3);
  const std::string id = j["calibration_id"].get<std::string>();
  EXPECT_NE(id.find("xsens-test/"), std::string::npos);
  // Apply it: the output records the calibration id, and the still start reads |a| = g.
  const CmdResult a = run_memsnav("calib apply " + x + "xsens_acc.mat --gyro-file " + x + "xsens_gyro.mat --store " +
                    (d / "store").string() + " --calibration " + id + " --out " + (d / "cal.csv").string());
  ASSERT_EQ(a.rc, 0) << a.out;
  std::ifstream in(d / "cal.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# calibration_id: " + id);
  while (std::getline(in, line) && line[0] == '#') {
  }
  std::getline(in, line);  // first data row after the header
  double t, ax, ay, az;
  ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &ax, &ay, &az), 4) << line;
  EXPECT_NEAR(std::sqrt(ax * ax + ay * ay + az * az), 9.81744, 0.05);
  fs::remove_all(d);
}

TEST(CliCalib, Mpu6050TurnCheckAfterBias) {
  const fs::path d = scratch();
  const std::string m = kSharedDataDir + "/mpu6050-set2/";
  const CmdResult s = run_memsnav("calib bias " + m + "unmoved-with-x-pointing-forward/mpu6050.csv --store " +
                    (d / "store").string() + " --serial mpu");
  ASSERT_EQ(s.rc, 0) << s.out;
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(s.out, sm, std::regex("calibration id: (\\S+)"))) << s.out;
  const std::string id = sm[1];
  const CmdResult a = run_memsnav("calib apply " + m + "rotate-ccw-around-z-pointing-up/mpu6050.csv --store " + (d / "store").string() +
                    " --calibration " + id + " --integrate");
  ASSERT_EQ(a.rc, 0) << a.out;
  ASSERT_TRUE(std::regex_search(a.out, sm, std::regex("z (-?[0-9.]+) deg"))) << a.out;
  const double z = std::stod(sm[1]);
  EXPECT_NEAR(z, 720.0, 0.03 * 720.0) << a.out;  // two ccw turns by hand (+-3 %, SOURCE.txt)
  fs::remove_all(d);
}

TEST(CliCalib, ClearErrorsWhereDataCannotDetermineTheModel) {
  const std::string m = kSharedDataDir + "/mpu6050-set2/";
  const CmdResult mp = run_memsnav("calib multi-position " + m + "unmoved-with-x-pointing-forward/mpu6050.csv --more " + m +
                     "unmoved-with-z-pointing-front-and-x-up/mpu6050.csv " + m +
                     "unmoved-with-z-pointing-front-and-y-down/mpu6050.csv --init-interval-s 1 --acc-init-bias 0");
  EXPECT_EQ(mp.rc, 2) << mp.out;
  EXPECT_NE(mp.out.find("record at least 12 static poses"), std::string::npos) << mp.out;
  const CmdResult th = run_memsnav("calib thermal " + m + "unmoved-with-x-pointing-forward/mpu6050.csv --col gyro_z_dps --temp-col temp_C "
                     "--temp-unit degC");
  EXPECT_EQ(th.rc, 2) << th.out;
  EXPECT_NE(th.out.find("temperature span"), std::string::npos) << th.out;
}

TEST(CliCalib, SimulatedRateTableAndThermal) {
  const fs::path d = scratch();
  ASSERT_EQ(run_memsnav("calib simulate rate-table --seed 5 --out " + (d / "rt.csv").string()).rc, 0);
  const CmdResult r = run_memsnav("calib rate-table " + (d / "rt.csv").string() +
                    " --col gyro_V --rates 0,20,50,100,150,-20,-50,-100,-150,0,60,-60 --accel-col f_mps2 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_NEAR(j["sf_per_dps"].get<double>(), 12.5e-3, 0.02e-3);
  EXPECT_NEAR(j["asymmetry_pct"].get<double>(), 0.8, 0.1);
  EXPECT_NEAR(j["g_sensitivity_per_mps2"].get<double>(), 2e-3, 0.2e-3);
  ASSERT_EQ(run_memsnav("calib simulate thermal --seed 6 --out " + (d / "th.csv").string()).rc, 0);
  const CmdResult t = run_memsnav("calib thermal " + (d / "th.csv").string() + " --col gyro_V --temp-col temp_V --json");
  ASSERT_EQ(t.rc, 0) << t.out;
  const auto k = nlohmann::json::parse(t.out.substr(t.out.find('{')));
  EXPECT_LT(k["rms_after"].get<double>(), 1.2e-3);  // simulated noise 1 mV
  EXPECT_GT(k["rms_before"].get<double>(), 20.0 * k["rms_after"].get<double>());
  fs::remove_all(d);
}

TEST(CliCalib, SimulatedMultiPositionRecoversTruth) {
  const fs::path d = scratch();
  const std::string p = (d / "sim").string();
  ASSERT_EQ(run_memsnav("calib simulate multi-position --seed 2 --poses 24 --out " + p).rc, 0);
  const CmdResult r = run_memsnav("calib multi-position " + p + "_acc.mat --gyro-file " + p + "_gyro.mat --json --compare-acc-calib " + p +
                    "_truth_acc.calib --compare-gyro-calib " + p + "_truth_gyro.calib");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["detection"]["static_poses"].get<int>(), 25);
  EXPECT_LT(j["accelerometer"]["cross_check"]["max_rel_K_difference"].get<double>(), 1e-3);
  EXPECT_LT(j["accelerometer"]["cross_check"]["max_abs_b_difference_counts"].get<double>(), 2.0);
  EXPECT_LT(j["gyroscope"]["cross_check"]["max_abs_T_difference"].get<double>(), 3e-3);
  EXPECT_LT(j["gyroscope"]["cross_check"]["max_rel_K_difference"].get<double>(), 3e-3);
  fs::remove_all(d);
}
