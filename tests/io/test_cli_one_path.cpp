// `allan` and `psd` read every file through the one reading path (csv source, TimeAxisCheck,
// unit_info): the same odd files are accepted or refused by both, with the same gaps and errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("memsnav_io_one_path_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

nlohmann::json json_of(const std::string& out) { return nlohmann::json::parse(out.substr(out.find('{'))); }

// n rows at 100 Hz of white noise; t_of(i) is the time of row i.
template <class T>
fs::path write_table(const std::string& name, const std::string& header, int n, int columns, T t_of,
                     double offset = 0.0, bool integers = false) {
  const auto p = scratch(name);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, 3.0);
  std::ofstream f(p);
  f.precision(17);
  f << header << "\n";
  for (int i = 0; i < n; ++i) {
    f << t_of(i);
    for (int c = 0; c < columns; ++c) {
      const double v = offset + nd(rng);
      f << "," << (integers ? std::round(v) : v);
    }
    f << "\n";
  }
  return p;
}

const auto k100hz = [](int i) { return 0.01 * i; };

}  // namespace

TEST(OneReadingPath, TwentyOneColumnsAreReadByPsdAndAllan) {
  std::string header = "t_s";
  for (int c = 0; c < 21; ++c) header += ",ch" + std::to_string(c) + "_dps";
  const auto f = write_table("wide.csv", header, 4000, 21, k100hz);
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + f.string() + " --channel ch20_dps --json" + (cmd == "allan" ? " --quiet" : ""));
    ASSERT_EQ(r.rc, 0) << cmd << ": " << r.out;
    EXPECT_NEAR(json_of(r.out)["rate_hz"].get<double>(), 100.0, 1e-6) << cmd;
  }
}

TEST(OneReadingPath, CountsWithoutKnownBitsAreOnlyCheckedToBeIntegers) {
  // A logger's counts around 9,800 (more than the test bed's 10 bits): no bits known, accepted.
  const auto f = write_table("counts.csv", "t_s,x_counts", 3000, 1, k100hz, 9800.0, true);
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + f.string() + (cmd == "allan" ? " --quiet" : ""));
    EXPECT_EQ(r.rc, 0) << cmd << ": " << r.out;
  }
  // The same counts with the file's own "# adc_bits: 10": out of range, file:line:field.
  const auto g = scratch("counts10.csv");
  {
    std::ifstream in(f);
    std::ofstream out(g);
    out << "# adc_bits: 10\n" << in.rdbuf();
  }
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + g.string() + (cmd == "allan" ? " --quiet" : ""));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(g.string() + ":3: field 'x_counts'"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("outside 0..1023"), std::string::npos) << cmd << ": " << r.out;
  }
  // Not integers: refused without bits too.
  const auto h = write_table("counts_frac.csv", "t_s,x_counts", 100, 1, k100hz, 9800.5, false);
  EXPECT_EQ(run_memsnav("allan " + h.string() + " --quiet").rc, 2);
  EXPECT_EQ(run_memsnav("psd " + h.string()).rc, 2);
}

TEST(OneReadingPath, ImuTkCountsAsAGenericTable) {
  const fs::path mat = fs::path(MEMSNAV_SHARED_DATA_DIR) / "imu_tk-xsens" / "xsens_gyro.mat";
  ASSERT_TRUE(fs::exists(mat)) << mat;
  const auto r = run_memsnav("allan " + mat.string() + " --time c0 --channel c3 --unit counts --quiet --json");
  ASSERT_EQ(r.rc, 0) << r.out.substr(0, 2000);
  // psd reads the same counts (values ~32,800: more than 10 bits, no "# adc_bits:" line).
  const auto p = run_memsnav("psd " + mat.string() + " --time c0 --channel c3 --unit counts --json");
  ASSERT_EQ(p.rc, 0) << p.out.substr(0, 2000);
}

TEST(OneReadingPath, MaxGapKeepsTheMedianAndBurstiness) {
  // Timestamps in bursts of 10 (9 steps of 1 ms, then 91 ms: mean 10 ms, median 1 ms).
  const auto f = write_table("bursty.csv", "t_s,gyro_z_dps", 20000, 1,
                             [](int i) { return 0.1 * (i / 10) + 0.001 * (i % 10); });
  for (const std::string extra : {"", " --max-gap-s 5"}) {
    const auto r = run_memsnav("allan " + f.string() + " --json --quiet" + extra);
    ASSERT_EQ(r.rc, 0) << extra << ": " << r.out;
    const auto j = json_of(r.out);
    EXPECT_NE(j["rate_source"].get<std::string>().find("bursts"), std::string::npos) << extra << ": " << r.out;
    EXPECT_EQ(j["gaps"].size(), 0u) << extra;
    EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 0.1) << extra;
  }
}

TEST(OneReadingPath, FarTimeIsAGapTimeBeyondInt64NsIsAnError) {
  // 1e9 s (31 years) is a gap for both commands, at the same line.
  const auto gap = write_table("far.csv", "t_s,gyro_z_dps", 5000, 1, [](int i) { return i == 4999 ? 1e9 : 0.01 * i; });
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + gap.string() + " --json" + (cmd == "allan" ? " --quiet" : ""));
    ASSERT_EQ(r.rc, 0) << cmd << ": " << r.out;
    const auto j = json_of(r.out);
    ASSERT_EQ(j["gaps"].size(), 1u) << cmd;
    EXPECT_EQ(j["gaps"][0]["line"].get<std::size_t>(), 5001u) << cmd;
    EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1e-6) << cmd;
  }
  // 1e12 s is beyond int64 nanoseconds (~292 years): file:line:field error for both.
  const auto bad = write_table("beyond.csv", "t_s,gyro_z_dps", 5000, 1, [](int i) { return i == 4999 ? 1e12 : 0.01 * i; });
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + bad.string() + (cmd == "allan" ? " --quiet" : ""));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(bad.string() + ":5001: field 't_s'"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("out of range"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(OneReadingPath, DuplicateAndBackwardTimesGiveTheSameErrorInBoth) {
  const auto dup = write_table("dup.csv", "t_s,gyro_z_dps", 100, 1, [](int i) { return 0.01 * (i == 50 ? 49 : i); });
  for (const std::string cmd : {"psd", "allan"}) {
    const auto r = run_memsnav(cmd + " " + dup.string() + (cmd == "allan" ? " --quiet" : ""));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(dup.string() + ":52: field 't_s': duplicate timestamp 0.49 s, same as line 51"),
              std::string::npos)
        << cmd << ": " << r.out;
  }
}

TEST(OneReadingPath, XioTimeColumnByNameAndDuplicateTimes) {
  // The x-io NGIMU file read as a generic table (csv:; a bare path is the xio format, which nudges
  // repeated times) repeats timestamps (line 4 equals line 3): refused by both commands with the one
  // check's words, accepted by both with --keep-duplicate-times.
  const fs::path f = fs::path(MEMSNAV_SHARED_DATA_DIR) / "xio-ngimu-loop" / "short_walk.csv";
  ASSERT_TRUE(fs::exists(f)) << f;
  for (const std::string cmd : {"psd", "allan"}) {
    const std::string args = cmd + " csv:" + f.string() + " --time 'Time (s)' --channel 'Gyroscope Z (deg/s)' --json" +
                             (cmd == "allan" ? " --quiet" : "");
    const auto r = run_memsnav(args);
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out.substr(0, 2000);
    EXPECT_NE(r.out.find(f.string() + ":4: field 'Time (s)': duplicate timestamp"), std::string::npos) << cmd << ": " << r.out;
    const auto k = run_memsnav(args + " --keep-duplicate-times");
    ASSERT_EQ(k.rc, 0) << cmd << ": " << k.out.substr(0, 2000);
    EXPECT_GT(json_of(k.out)["rate_hz"].get<double>(), 0.0) << cmd;
  }
}

TEST(OneReadingPath, TimePolicyIsOneOptionOfEveryCommandThatReadsRecordings) {
  // A repeated timestamp (line 52 equals line 51): refused by default and with --time-policy refuse,
  // read with keep (the times only never decrease) and nudge (1 us after the previous), the same in
  // every command; an unknown policy is a usage error naming the option.
  const auto dup = write_table("dup-policy.csv", "t_s,gyro_z_dps", 2000, 1,
                               [](int i) { return 0.01 * (i == 50 ? 49 : i); });
  for (const std::string cmd : {"psd", "allan"}) {
    const std::string args = cmd + " " + dup.string() + " --json" + (cmd == "allan" ? " --quiet" : "");
    for (const std::string refused : {"", " --time-policy refuse"}) {
      const auto r = run_memsnav(args + refused);
      EXPECT_EQ(r.rc, 2) << cmd << refused << ": " << r.out;
      EXPECT_NE(r.out.find(dup.string() + ":52: field 't_s': duplicate timestamp 0.49 s"), std::string::npos)
          << cmd << refused << ": " << r.out;
    }
    for (const std::string policy : {"keep", "nudge"}) {
      const auto r = run_memsnav(args + " --time-policy " + policy);
      ASSERT_EQ(r.rc, 0) << cmd << " " << policy << ": " << r.out.substr(0, 2000);
      EXPECT_NEAR(json_of(r.out)["rate_hz"].get<double>(), 100.0, 0.1) << cmd << " " << policy;
    }
    const auto bad = run_memsnav(args + " --time-policy sometimes");
    EXPECT_EQ(bad.rc, 64) << cmd << ": " << bad.out;
    EXPECT_NE(bad.out.find("--time-policy"), std::string::npos) << cmd << ": " << bad.out;
    EXPECT_NE(bad.out.find("refuse | keep | nudge"), std::string::npos) << cmd << ": " << bad.out;
  }
  // The x-io NGIMU format nudges its repeated times when no policy is given; a policy asked for
  // replaces the format's default (psd, navigate and spec-check go through the same open_source).
  const fs::path xio = fs::path(MEMSNAV_SHARED_DATA_DIR) / "xio-ngimu-loop" / "short_walk.csv";
  ASSERT_TRUE(fs::exists(xio)) << xio;
  const auto nudged = run_memsnav("psd " + xio.string() + " --channel gyro_z_dps --json");
  ASSERT_EQ(nudged.rc, 0) << nudged.out.substr(0, 2000);
  for (const std::string& cmd : {"psd " + xio.string() + " --channel gyro_z_dps", "navigate " + xio.string() + " --quiet"}) {
    const auto r = run_memsnav(cmd + " --time-policy refuse");
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out.substr(0, 2000);
    EXPECT_NE(r.out.find(xio.string() + ":4: field 'Time (s)': duplicate timestamp"), std::string::npos)
        << cmd << ": " << r.out.substr(0, 2000);
  }
}
