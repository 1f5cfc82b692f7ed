// `memsnav psd` end to end: a legacy one-number-per-line white-noise file of known sigma, and the real
// MPU6050 still recording whose timestamps come in bursts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace {
using memsnav::test::stdout_of;
}  // namespace

TEST(PsdCli, LegacyWhiteNoiseGivesTwoSigmaSquaredOverFs) {
  const memsnav::test::ScratchDir dir("psd-white");
  const auto path = dir / "white.txt";
  {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> nd(0.0, 0.02);
    std::ofstream f(path);
    for (int i = 0; i < 50000; ++i) f << nd(rng) << "\n";
  }
  int rc = 0;
  const auto j = nlohmann::json::parse(stdout_of("psd " + path.string() + " --rate 50 --json", rc));
  EXPECT_EQ(rc, 0);
  EXPECT_NEAR(j["density"].get<double>(), 0.02 * std::sqrt(2.0 / 50.0), 0.03 * 0.02 * std::sqrt(2.0 / 50.0));
  EXPECT_NEAR(j["psd_integral"].get<double>(), 0.02 * 0.02, 0.03 * 0.02 * 0.02);
  // No rate, no time column: an error naming the fix.
  stdout_of("psd " + path.string(), rc);
  EXPECT_EQ(rc, 2);
  stdout_of("psd " + path.string() + " --rate 50 --band 30,40", rc);  // above Nyquist
  EXPECT_EQ(rc, 2);
}

TEST(PsdCli, Mpu6050BurstyTimestampsUseTheMeanInterval) {
  const std::string f = std::string(MEMSNAV_SHARED_DATA_DIR) + "/mpu6050-set2/unmoved-with-x-pointing-forward-10min/mpu6050.csv";
  if (!std::filesystem::exists(f)) GTEST_FAIL() << "shared data missing: " << f;
  int rc = 0;
  const auto j = nlohmann::json::parse(stdout_of("psd " + f + " --channel gyro_z_dps --profile adxrs150 --json", rc));
  EXPECT_EQ(rc, 0);
  // SOURCE.txt: mean dt about 0.0100 s, median about 0.002 s.
  EXPECT_NEAR(j["rate_hz"].get<double>(), 99.3, 0.5);
  EXPECT_NE(j["rate_note"].get<std::string>().find("bursty"), std::string::npos);
  EXPECT_EQ(j["channel"], "gyro_z_dps");
  EXPECT_GT(j["density_display"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["datasheet_density"].get<double>(), 0.05 * M_PI / 180.0);
  stdout_of("psd " + f + " --channel no_such_column", rc);
  EXPECT_EQ(rc, 2);
}

// ---- bad clocks and values (issue 12) ----

namespace {
std::filesystem::path scratch(const std::string& name) {
  static const memsnav::test::ScratchDir d("psd-cli");
  return d / name;
}
// 100 Hz white noise; t_of(i) gives the timestamp of row i, value_of(i) overrides a value (or NaN = none).
template <class T, class V>
std::filesystem::path write_100hz(const std::string& name, int n, T t_of, V value_of) {
  const auto path = scratch(name);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0.0, 0.1);
  std::ofstream f(path);
  f << "t_s,gyro_z_dps\n";
  f.precision(17);
  for (int i = 0; i < n; ++i) {
    const double v = nd(rng);
    const double o = value_of(i);
    f << t_of(i) << "," << (std::isnan(o) ? v : o) << "\n";
  }
  return path;
}
double none(int) { return std::nan(""); }
}  // namespace

TEST(PsdCli, FiveSecondGapIsDetectedAndTheRateIsTheRealOne) {
  const auto gap = write_100hz("gap.csv", 20000, [](int i) { return 0.01 * i + (i >= 10000 ? 5.0 : 0.0); }, none);
  const auto r = memsnav::test::run_memsnav("psd " + gap.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  // Without gap detection the mean interval over the 5 s hole gives 97.56 Hz.
  EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1e-6);
  ASSERT_EQ(j["gaps"].size(), 1u);
  EXPECT_EQ(j["gaps"][0]["line"].get<std::size_t>(), 10002u);  // header + 10000 rows before it
  EXPECT_NEAR(j["gaps"][0]["dt_s"].get<double>(), 5.01, 1e-9);
  // White noise of 0.1 deg/s: density sigma sqrt(2/fs) in rad/s, within 5 % (pooled segments).
  const double expect = 0.1 * M_PI / 180.0 * std::sqrt(2.0 / 100.0);
  EXPECT_NEAR(j["density"].get<double>(), expect, 0.05 * expect);
  // --max-gap-s 10 joins the pieces again (and the rate is the mean over the hole).
  const auto r2 = memsnav::test::run_memsnav("psd " + gap.string() + " --json --max-gap-s 10");
  ASSERT_EQ(r2.rc, 0) << r2.out;
  const auto j2 = nlohmann::json::parse(r2.out.substr(r2.out.find('{')));
  EXPECT_EQ(j2["gaps"].size(), 0u);
  EXPECT_LT(j2["rate_hz"].get<double>(), 98.0);
  EXPECT_EQ(memsnav::test::run_memsnav("psd " + gap.string() + " --max-gap-s -1").rc, 64);
}

TEST(PsdCli, OneFarTimestampIsAGapNotARate) {
  // 1e9 s: finite and within int64 ns, so a gap (1e12 s is beyond it: an error, tests/io one path).
  const auto f = write_100hz("t1e9.csv", 5000, [](int i) { return i == 4999 ? 1e9 : 0.01 * i; }, none);
  const auto r = memsnav::test::run_memsnav("psd " + f.string() + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1e-6);  // was 0.0000 Hz
  ASSERT_EQ(j["gaps"].size(), 1u);
  EXPECT_EQ(j["gaps"][0]["line"].get<std::size_t>(), 5001u);
  EXPECT_EQ(j["samples"].get<std::size_t>(), 4999u);  // the lone sample after the gap is not used
  // allan sees the same gap at the same line.
  const auto a = memsnav::test::run_memsnav("allan " + f.string() + " --json --quiet");
  ASSERT_EQ(a.rc, 0) << a.out;
  const auto ja = nlohmann::json::parse(a.out.substr(a.out.find('{')));
  ASSERT_EQ(ja["gaps"].size(), 1u);
  EXPECT_EQ(ja["gaps"][0]["line"].get<std::size_t>(), 5001u);
}

TEST(PsdCli, HugeFiniteValueIsRefusedWithFileLineField) {
  const auto f = write_100hz("huge.csv", 3000, [](int i) { return 0.01 * i; }, [](int i) { return i == 1234 ? 1e308 : std::nan(""); });
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = memsnav::test::run_memsnav(cmd + " " + f.string() + (cmd == "allan" ? " --quiet" : ""));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(f.string() + ":1236: field 'gyro_z_dps'"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("not physical"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(PsdCli, ReadsWhatAllanReads) {
  // Time column names and units that allan accepted and psd refused before: t_ns in nanoseconds,
  // "timestamp", --time for a bare column and --unit for a name without suffix.
  const auto ns = scratch("ns.csv");
  {
    std::ofstream f(ns);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> nd(0.0, 1.0);
    f << "t_ns,rate\n";
    for (long i = 0; i < 4000; ++i) f << i * 5000000L << "," << nd(rng) << "\n";
  }
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = memsnav::test::run_memsnav(cmd + " " + ns.string() + " --unit dps --json" + (cmd == "allan" ? " --quiet" : ""));
    ASSERT_EQ(r.rc, 0) << cmd << ": " << r.out;
    const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
    EXPECT_NEAR(j["rate_hz"].get<double>(), 200.0, 1e-6) << cmd;
  }
  const auto r = memsnav::test::run_memsnav("psd " + ns.string() + " --time t_ns --channel rate --json");
  ASSERT_EQ(r.rc, 0) << r.out;
}
