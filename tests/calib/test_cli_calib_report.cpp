// The report's calibration steps under `memsnav calib` (bias, two-position tumble, gyro rate, R_null,
// capacitor, Nyquist) through the built executable.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iomanip>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include "scratch.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {
struct Run {
  int rc = -1;
  std::string out;  // stdout + stderr
};

// stdout + stderr of `memsnav ARGS` with the bundled profiles only (MEMSNAV_PROFILE_DIR cleared).
Run run(const std::string& args, const std::string& profile_dir = "") {
  memsnav::test::RunOptions o;
  o.env = "MEMSNAV_PROFILE_DIR=" + profile_dir;
  const auto c = memsnav::test::run_memsnav(args, o);
  return Run{c.rc, c.out};
}

fs::path dir() {
  static const memsnav::test::ScratchDir d("cli-calib-report");
  return d.path();
}

// A still recording in counts: gyro 533 for the first 50 frames then 534, acc 512/508.
fs::path still_csv() {
  const auto p = dir() / "still.csv";
  std::ofstream f(p);
  f << "# profile: testbed-2007\nt_s,acc_x_counts,acc_y_counts,gyro_z_counts\n";
  for (int i = 0; i < 120; ++i) f << i * 0.165 << "," << 512 << "," << 508 << "," << (i < 50 ? 533 : 534) << "\n";
  return p;
}

fs::path report_const_csv(const std::string& name, const std::string& channel, double value, int n = 40) {
  const auto p = dir() / name;
  std::ofstream f(p);
  f << std::setprecision(17) << "t_s," << channel << "\n";
  for (int i = 0; i < n; ++i) f << i * 0.165 << "," << value << "\n";
  return p;
}
}  // namespace

TEST(CliCalibReport, BiasGyroFirstAndStore) {
  const auto store = dir() / "store";
  const auto r = run("calib bias " + still_csv().string() + " --json --store " + store.string() + " --serial u1");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["channels"].size(), 3U);
  EXPECT_EQ(j["channels"][0]["channel"], "gyro_z_counts");
  EXPECT_DOUBLE_EQ(j["channels"][0]["mean"].get<double>(), 533.0);  // frames 0..49
  EXPECT_EQ(j["channels"][1]["first"], 50);
  EXPECT_DOUBLE_EQ(j["channels"][1]["mean_V"].get<double>(), 512 * 5.0 / 1023);
  const std::string id = j["stored_id"];
  const auto file = store / (id + ".yaml");
  ASSERT_TRUE(fs::is_regular_file(file)) << file;
  std::ifstream in(file);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("method: bias-average"), std::string::npos);
  EXPECT_NE(text.find("still.csv"), std::string::npos);
  EXPECT_NE(text.find("gyro_z_bias_V"), std::string::npos);
  // Points beyond the recording: exit 2.
  const auto few = run("calib bias " + still_csv().string() + " --points 70");
  EXPECT_EQ(few.rc, 2) << few.out;
}

TEST(CliCalibReport, BadCountsExit2NamesLineAndColumn) {
  const auto p = dir() / "badcounts.csv";
  std::ofstream(p) << "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n0,512,512,512\n0.165,512,1024,512\n";
  const auto r = run("calib bias " + p.string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find(p.string() + ":3: field 'acc_y_counts'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("above full scale"), std::string::npos) << r.out;
  const auto q = dir() / "backwards.csv";
  std::ofstream(q) << "t_s,gyro_z_counts\n0,512\n0.2,512\n0.1,512\n";
  const auto r2 = run("calib tumble --plus-file " + q.string() + " --minus-file " + q.string() + " --channel gyro_z_counts");
  EXPECT_EQ(r2.rc, 2);
  EXPECT_NE(r2.out.find(":4: field 't_s'"), std::string::npos) << r2.out;
}

TEST(CliCalibReport, LegacyOneNumberPerLine) {
  const auto p = dir() / "gyro.txt";
  {
    std::ofstream f(p);
    for (int i = 0; i < 60; ++i) f << (i % 2 ? 532 : 534) << "\n";
  }
  const auto r = run("calib bias " + p.string() + " --points 50 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["channels"][0]["mean"].get<double>(), 533.0);
}

TEST(CliCalibReport, TumbleAndGyroRate) {
  // +1 g at 3.48 V and -1 g at 1.48 V expressed in volts directly (report Table 12).
  const auto plus = report_const_csv("plus.csv", "acc_x_V", 3.48);
  const auto minus = report_const_csv("minus.csv", "acc_x_V", 1.48);
  auto r = run("calib tumble --plus-file " + plus.string() + " --minus-file " + minus.string() + " --channel acc_x_V --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["sf_V_per_g"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["bias_V"].get<double>(), 2.48, 1e-12);
  EXPECT_TRUE(j["sf_within_datasheet"].get<bool>());
  // Table 13 in volts.
  const auto still = report_const_csv("gstill.csv", "gyro_z_V", 2.603519);
  const auto rot = report_const_csv("grot.csv", "gyro_z_V", 2.580146);
  r = run("calib gyro-rate --still " + still.string() + " --rotating " + rot.string() +
          " --rate-dps -2 --channel gyro_z_V --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["sensitivity_mV_per_dps"].get<double>(), 11.6865, 1e-6);
  EXPECT_TRUE(j["within_datasheet"].get<bool>());
}

TEST(CliCalibReport, RnullCapacitorNyquist) {
  auto r = run("calib rnull --null0-V 2.57 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["R_null_ohm"].get<double>(), 2.5 * 180e3 / 0.07, 1e-3);
  EXPECT_EQ(j["connect_to"], "supply");
  r = run("calib capacitor --profile adxrs150 --bandwidth-hz 1 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["C_F"].get<double>(), 0.8842e-6, 1e-10);
  r = run("calib nyquist --testbed testbed-2007");
  EXPECT_EQ(r.rc, 0) << r.out;
  r = run("calib nyquist --testbed testbed-2007-initial");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("EXCEEDS"), std::string::npos) << r.out;
  r = run("calib nyquist --profile adxl203 --C-uF 4.7 --rate-hz 6.06");
  EXPECT_EQ(r.rc, 0) << r.out;
}

TEST(CliCalibReport, TumbleRefersRatiometricResultToNominalSupply) {
  // At Vs = 4.8 V a ratiometric ADXL203 with the typical figures reads 2.4 +- 0.96 V at +-1 g.
  auto write = [](const std::string& name, double v) {
    const auto p = dir() / name;
    std::ofstream f(p);
    f << std::setprecision(17) << "t_s,acc_y_V,supply_V\n";
    for (int i = 0; i < 20; ++i) f << i * 0.165 << "," << v << "," << 4.8 << "\n";
    return p;
  };
  const auto plus = write("splus.csv", 3.36), minus = write("sminus.csv", 1.44);
  const auto r = run("calib tumble --plus-file " + plus.string() + " --minus-file " + minus.string() + " --channel acc_y_V --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["sf_V_per_g"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(j["bias_V"].get<double>(), 2.5, 1e-12);
  EXPECT_NEAR(j["supply_measured_V"].get<double>(), 4.8, 1e-12);
}
