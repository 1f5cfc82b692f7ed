// `memsnav psd` end to end: a legacy one-number-per-line white-noise file of known sigma, and the real
// MPU6050 still recording whose timestamps come in bursts.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

namespace {
std::string run(const std::string& args, int& rc) {
  const std::string cmd = std::string(MEMSNAV_EXE) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  rc = WEXITSTATUS(pclose(p));
  return out;
}
}  // namespace

TEST(PsdCli, LegacyWhiteNoiseGivesTwoSigmaSquaredOverFs) {
  const auto path = std::filesystem::temp_directory_path() / ("memsnav_h7_white_" + std::to_string(::getpid()) + ".txt");
  {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> nd(0.0, 0.02);
    std::ofstream f(path);
    for (int i = 0; i < 50000; ++i) f << nd(rng) << "\n";
  }
  int rc = 0;
  const auto j = nlohmann::json::parse(run("psd " + path.string() + " --rate 50 --json", rc));
  EXPECT_EQ(rc, 0);
  EXPECT_NEAR(j["density"].get<double>(), 0.02 * std::sqrt(2.0 / 50.0), 0.03 * 0.02 * std::sqrt(2.0 / 50.0));
  EXPECT_NEAR(j["psd_integral"].get<double>(), 0.02 * 0.02, 0.03 * 0.02 * 0.02);
  // No rate, no time column: an error naming the fix.
  run("psd " + path.string(), rc);
  EXPECT_EQ(rc, 2);
  run("psd " + path.string() + " --rate 50 --band 30,40", rc);  // above Nyquist
  EXPECT_EQ(rc, 2);
  std::filesystem::remove(path);
}

TEST(PsdCli, Mpu6050BurstyTimestampsUseTheMeanInterval) {
  const std::string f = std::string(MEMSNAV_SHARED_DATA_DIR) + "/mpu6050-set2/unmoved-with-x-pointing-forward-10min/mpu6050.csv";
  if (!std::filesystem::exists(f)) GTEST_FAIL() << "shared data missing: " << f;
  int rc = 0;
  const auto j = nlohmann::json::parse(run("psd " + f + " --channel gyro_z_dps --profile adxrs150 --json", rc));
  EXPECT_EQ(rc, 0);
  // SOURCE.txt: mean dt about 0.0100 s, median about 0.002 s.
  EXPECT_NEAR(j["rate_hz"].get<double>(), 99.3, 0.5);
  EXPECT_NE(j["rate_note"].get<std::string>().find("bursty"), std::string::npos);
  EXPECT_EQ(j["channel"], "gyro_z_dps");
  EXPECT_GT(j["density_display"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["datasheet_density"].get<double>(), 0.05 * M_PI / 180.0);
  run("psd " + f + " --channel no_such_column", rc);
  EXPECT_EQ(rc, 2);
}
