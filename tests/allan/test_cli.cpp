// `memsnav allan` end to end: JSON shape, gaps, imu.yaml keys, bad input, real data files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "memsnav/sim/rng.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;

namespace {
struct Out {
  int rc = -1;
  std::string out;
};
// The last run's stderr, for err_text(): stdout and stderr are kept apart (the JSON is on stdout).
memsnav::test::CmdResult g_last;
Out run(const std::string& args) {
  g_last = memsnav::test::run_memsnav("allan " + args, memsnav::test::Streams::separate);
  return Out{g_last.rc, g_last.out};
}
std::string err_text() { return g_last.err; }
// One scratch folder per test process (CTest runs the tests of this file in parallel processes).
fs::path tmpdir() {
  static const memsnav::test::ScratchDir d("allan-cli");
  fs::create_directories(d.path());  // a test may have removed it
  return d.path();
}
const fs::path kData(MEMSNAV_SHARED_DATA_DIR);
}  // namespace

TEST(AllanCli, JsonShapeGapsAndImuYaml) {
  const fs::path d = tmpdir();
  const fs::path csv = d / "rec.csv";
  {
    std::ofstream f(csv);
    f << "# source: test\nt_s,gyro_z_dps,acc_x_g\n";
    auto eng = memsnav::sim::make_engine(5, 0);
    std::normal_distribution<double> g(0.0, 1.0);
    double t = 0.0;
    for (int i = 0; i < 40000; ++i) {
      if (i == 25000) t += 2.0;  // a 2 s hole
      f << t << ',' << 0.5 + 0.1 * g(eng) << ',' << 0.001 * g(eng) << '\n';
      t += 0.01;
    }
  }
  const auto o = run(csv.string() + " --channel gyro_z_dps --channel acc_x_g --json --imu-yaml " +
                     (d / "imu.yaml").string() + " --plot " + (d / "a.png").string());
  ASSERT_EQ(o.rc, 0) << err_text();
  std::istringstream lines(o.out);
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    for (const char* k : {"channel", "rate_hz", "n", "tau_s", "adev", "adev_lo", "adev_hi", "n_terms", "fit"})
      EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1e-6);
    EXPECT_EQ(j["n"].get<int>(), 40000);
    ASSERT_EQ(j["gaps"].size(), 1u);
    EXPECT_NEAR(j["gaps"][0]["dt_s"].get<double>(), 2.01, 1e-6);
    EXPECT_EQ(j["segments"].get<int>(), 2);
    const auto tau = j["tau_s"].get<std::vector<double>>();
    const auto dev = j["adev"].get<std::vector<double>>();
    const auto lo = j["adev_lo"].get<std::vector<double>>();
    const auto hi = j["adev_hi"].get<std::vector<double>>();
    ASSERT_EQ(tau.size(), dev.size());
    ASSERT_GE(tau.size(), 8u);
    for (std::size_t i = 0; i < tau.size(); ++i) {
      EXPECT_TRUE(std::isfinite(dev[i]));
      EXPECT_LT(lo[i], dev[i]);
      EXPECT_GT(hi[i], dev[i]);
    }
    // white noise of std s at 100 Hz: ADEV(0.01 s) = s
    const double s = j["channel"] == "gyro_z_dps" ? 0.1 : 0.001;
    EXPECT_NEAR(dev[0] / s, 1.0, 0.02);
    EXPECT_TRUE(j["fit"]["N"]["sum_fit"].contains("si"));
    // a gapped record: the sum fit falls back to diagonal weights and reports no 1-sigma
    EXPECT_EQ(j["fit"]["sum_fit_covariance"], "diagonal");
    EXPECT_TRUE(j["fit"]["N"]["sum_fit"]["sd"].is_null());
    ++count;
  }
  EXPECT_EQ(count, 2);
  std::ifstream y(d / "imu.yaml");
  std::stringstream ys;
  ys << y.rdbuf();
  for (const char* k : {"gyroscope_noise_density:", "gyroscope_random_walk:", "accelerometer_noise_density:",
                        "accelerometer_random_walk:", "update_rate:"})
    EXPECT_NE(ys.str().find(k), std::string::npos) << k;
  // gyro noise density: 0.1 deg/s * sqrt(0.01 s) in rad/s/sqrt(Hz)
  const auto pos = ys.str().find("gyroscope_noise_density:");
  const double gnd = std::stod(ys.str().substr(pos + 24));
  EXPECT_NEAR(gnd / (0.1 * 0.1 * 3.14159265358979 / 180.0), 1.0, 0.03);
  EXPECT_TRUE(fs::exists(d / "a.png") || err_text().find("gnuplot") != std::string::npos);
  fs::remove_all(d);
}

TEST(AllanCli, SumFitUncertaintyWithoutGaps) {
  // Contiguous white noise: the full-covariance fit gives N with its 1-sigma, in human units and SI alike.
  const fs::path d = tmpdir();
  const fs::path csv = d / "white.csv";
  {
    std::ofstream f(csv);
    f << "t_s,gyro_z_dps\n";
    auto eng = memsnav::sim::make_engine(9, 0);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < 60000; ++i) f << 0.01 * i << ',' << 0.2 + 0.1 * g(eng) << '\n';
  }
  const auto o = run(csv.string() + " --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["fit"]["sum_fit_covariance"], "full (OADEV GLS)");
  const auto& n = j["fit"]["N"]["sum_fit"];
  const double nv = n["value"].get<double>(), nsd = n["sd"].get<double>();
  EXPECT_NEAR(nv, 0.1 * std::sqrt(0.01), 0.05 * 0.1 * std::sqrt(0.01));  // N = sigma sqrt(tau0)
  EXPECT_GT(nsd, 0.0);
  EXPECT_LT(nsd, 0.05 * nv);
  EXPECT_NEAR(n["si_sd"].get<double>() / n["si"].get<double>(), nsd / nv, 1e-9);
  EXPECT_NEAR(n["human_sd"].get<double>() / n["human"].get<double>(), nsd / nv, 1e-9);
}

TEST(AllanCli, DefaultBoundsMatchStable32PhaseDat) {
  // The command's defaults (1-sigma confidence, Stable32 EDF and chi-square) reproduce the Stable32
  // octave tables' MinSigma/MaxSigma to 1e-4, not only the library called with explicit options.
  const fs::path ref = kData / "allan-reference" / "phasedat";
  for (const char* kind : {"oadev", "adev"}) {
    const auto o = run((ref / "PHASE.DAT").string() + " --integrated --rate 1 --kind " + kind + " --json --quiet");
    ASSERT_EQ(o.rc, 0) << err_text();
    const auto j = nlohmann::json::parse(o.out);
    const auto tau = j["tau_s"].get<std::vector<double>>();
    const auto lo = j["adev_lo"].get<std::vector<double>>(), hi = j["adev_hi"].get<std::vector<double>>();
    std::ifstream in(ref / (std::string("phase_dat_") + kind + "_octave.txt"));
    std::string line;
    std::size_t rows = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ss(line);
      double af = 0, t = 0, n = 0, alpha = 0, rlo = 0, sigma = 0, rhi = 0;
      if (!(ss >> af >> t >> n >> alpha >> rlo >> sigma >> rhi)) continue;
      const auto it = std::find(tau.begin(), tau.end(), t);
      ASSERT_NE(it, tau.end()) << kind << " tau " << t;
      const auto i = static_cast<std::size_t>(it - tau.begin());
      EXPECT_NEAR(lo[i] / rlo, 1.0, 1e-4) << kind << " tau " << t;
      EXPECT_NEAR(hi[i] / rhi, 1.0, 1e-4) << kind << " tau " << t;
      ++rows;
    }
    EXPECT_EQ(rows, 8u) << kind;
  }
}

TEST(AllanCli, BadInputExitsTwoWithLine) {
  const fs::path d = tmpdir();
  {
    std::ofstream f(d / "bad.csv");
    f << "t_s,gyro_z_dps\n0,1\n0.01,2\n0.02,3\n0.015,4\n0.03,5\n";
  }
  auto o = run((d / "bad.csv").string() + " --channel gyro_z_dps");
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(err_text().find(":5"), std::string::npos) << err_text();  // line 5 is the step back
  o = run((d / "bad.csv").string() + " --channel nope");
  EXPECT_EQ(o.rc, 2);
  {
    std::ofstream f(d / "nan.txt");
    f << "1\n2\nnan\n3\n";
  }
  o = run((d / "nan.txt").string() + " --rate 10");
  EXPECT_EQ(o.rc, 2);
  o = run((d / "nan.txt").string());  // no time column, no --rate
  EXPECT_EQ(o.rc, 2);
  fs::remove_all(d);
}

// The record is read on a thread of its own, blocks of 65 536 rows ahead of the estimator: gaps in
// later blocks reach the estimator with their times, and an error deep in the file is the one the
// single-threaded read gave (exit 2 naming its line), not a hang or a crash.
TEST(AllanCli, GapsAndErrorsInLaterBlocksOfALongRecord) {
  const fs::path d = tmpdir();
  const fs::path csv = d / "long.csv";
  const auto write = [&](int bad_line) {
    std::ofstream f(csv);
    f << "t_s,gyro_z_dps\n";
    double t = 0.0;
    for (int i = 0; i < 300000; ++i) {
      if (i == 150000) t += 1.0;  // gaps in the third and the fifth block
      if (i == 270000) t += 2.0;
      if (i + 2 == bad_line) f << t << ",1e400\n";
      else f << t << ',' << 0.01 * (i % 7) << '\n';
      t += 0.01;
    }
  };
  write(0);
  auto o = run(csv.string() + " --channel gyro_z_dps --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out.substr(0, o.out.find('\n')));
  EXPECT_EQ(j["n"].get<int>(), 300000);
  ASSERT_EQ(j["gaps"].size(), 2u);
  EXPECT_NEAR(j["gaps"][0]["dt_s"].get<double>(), 1.01, 1e-6);
  EXPECT_NEAR(j["gaps"][1]["dt_s"].get<double>(), 2.01, 1e-6);
  // On one core the blocks are read in turn, without the thread: the same output byte for byte.
  const fs::path serial = d / "one_core.json";
  const std::string cmd = std::string("taskset -c 0 '") + MEMSNAV_EXE + "' allan '" + csv.string() +
                          "' --channel gyro_z_dps --json --quiet > '" + serial.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(serial, std::ios::binary);
  std::stringstream serial_out;
  serial_out << in.rdbuf();
  EXPECT_EQ(serial_out.str(), o.out);
  write(250001);
  o = run(csv.string() + " --channel gyro_z_dps --quiet");
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(err_text().find(":250001"), std::string::npos) << err_text();
  EXPECT_NE(err_text().find("out of range"), std::string::npos) << err_text();
  fs::remove_all(d);
}

TEST(AllanCli, OneNumberPerLineExplicitTausShortData) {
  const fs::path d = tmpdir();
  {
    std::ofstream f(d / "y.txt");
    for (int i = 0; i < 200; ++i) f << (i % 7) * 0.1 << '\n';
  }
  const auto o = run((d / "y.txt").string() + " --rate 10 --taus 0.1,1,5,100 --json");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["tau_s"].size(), 3u);  // 100 s needs 2001 samples
  ASSERT_EQ(j["skipped_tau_s"].size(), 1u);
  EXPECT_NEAR(j["skipped_tau_s"][0].get<double>(), 100.0, 1e-9);
  EXPECT_NE(err_text().find("omitted"), std::string::npos);
  fs::remove_all(d);
}

TEST(AllanCli, RealBurstyTimestampsMpu6050) {
  // Timestamps in bursts (median dt 2 ms, mean 10 ms): the rate is the mean rate, the samples are
  // taken as evenly spaced; the longest steps (0.2-0.5 s) are followed by a catch-up (buffered, not
  // lost samples), so by default there is no gap; a 0.4 s limit splits at the 0.497 s step.
  const auto f = kData / "mpu6050-set2" / "unmoved-with-x-pointing-forward-10min" / "mpu6050.csv";
  const auto o = run(f.string() + " --channel gyro_x_dps --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 99.3, 0.5);
  EXPECT_EQ(j["gaps"].size(), 0u);
  const auto o2 = run(f.string() + " --channel gyro_x_dps --json --quiet --max-gap-s 0.4");
  ASSERT_EQ(o2.rc, 0) << err_text();
  const auto j2 = nlohmann::json::parse(o2.out);
  ASSERT_EQ(j2["gaps"].size(), 1u);
  EXPECT_NEAR(j2["gaps"][0]["dt_s"].get<double>(), 0.496921, 1e-5);
  EXPECT_NE(j["rate_source"].get<std::string>().find("bursts"), std::string::npos);
  EXPECT_GT(j["tau_s"].size(), 10u);
}

TEST(AllanCli, WhitespaceRawCountsXsens) {
  const auto f = kData / "imu_tk-xsens" / "xsens_gyro.mat";
  const auto o = run(f.string() + " --time c0 --channel c3 --unit counts --taus 0.1,1,10 --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["unit"].get<std::string>(), "counts");
  EXPECT_EQ(j["tau_s"].size(), 3u);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1.0);
}

TEST(AllanCli, AllTausInMemory) {
  const fs::path d = tmpdir();
  {
    std::ofstream f(d / "y.txt");
    auto eng = memsnav::sim::make_engine(9, 0);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < 3000; ++i) f << g(eng) << '\n';
  }
  const auto o = run((d / "y.txt").string() + " --rate 1 --taus all --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["tau_s"].size(), 750u);  // m = 1 .. (N-1)/4 with N = 3001 phase points
  fs::remove_all(d);
}

TEST(AllanCli, BadCountsAndSizesAreUsageErrorsNamingTheOption) {
  const fs::path d = tmpdir();
  {
    std::ofstream f(d / "y.txt");
    for (int i = 0; i < 500; ++i) f << (i % 5) * 0.1 << '\n';
  }
  const std::string y = (d / "y.txt").string();
  struct Case {
    std::string args, option;
  };
  for (const Case& c : {Case{"--per-decade 0", "--per-decade"}, Case{"--per-decade -3", "--per-decade"},
                        Case{"--max-gap-s -1", "--max-gap-s"}, Case{"--max-gap-s 0", "--max-gap-s"},
                        Case{"--rate 0", "--rate"}, Case{"--rate -5", "--rate"}, Case{"--taus 0.1,-2", "--taus"},
                        Case{"--taus abc", "--taus"}, Case{"--unit furlongs", "--unit"}}) {
    const auto o = run(y + " --rate 10 " + c.args);
    EXPECT_EQ(o.rc, 64) << c.args << ": " << err_text();
    EXPECT_EQ(err_text().rfind(c.option + ":", 0), 0u) << c.args << ": " << err_text();
  }
  fs::remove_all(d);
}

TEST(AllanCli, TauNotAMultipleOfTheIntervalSaysWhatWasUsed) {
  const fs::path d = tmpdir();
  {
    std::ofstream f(d / "k.txt");
    auto eng = memsnav::sim::make_engine(4, 0);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < 20000; ++i) f << g(eng) << '\n';
  }
  const auto o = run((d / "k.txt").string() + " --rate 1000 --taus 0.0015,0.01 --json --quiet");
  ASSERT_EQ(o.rc, 0) << err_text();
  const auto j = nlohmann::json::parse(o.out);
  ASSERT_EQ(j["tau_s"].size(), 2u);
  EXPECT_NEAR(j["tau_s"][0].get<double>(), 0.002, 1e-12);  // m = 2 (0.0015 s is 1.5 samples)
  EXPECT_NEAR(j["tau_s"][1].get<double>(), 0.01, 1e-12);
  bool said = false;
  for (const auto& n : j["notes"]) said = said || (n.get<std::string>().find("used m = 2, tau = 0.002 s") != std::string::npos);
  EXPECT_TRUE(said) << j["notes"].dump();
  EXPECT_NE(err_text().find("0.0015"), std::string::npos) << err_text();
  fs::remove_all(d);
}

namespace {
// A raw logger file whose first line was cut short (no header, 2 fields where the rest have 3), as
// ../shared/data/rtk-imu-walk/imu_1730.csv: refused with the line named and the likely cause; read
// with --skip-rows 1 by allan and psd alike.
TEST(AllanCli, SkipRowsReadsALoggerFileWithATruncatedFirstLine) {
  const fs::path d = tmpdir();
  const fs::path csv = d / "raw.csv";
  {
    std::ofstream f(csv);
    std::mt19937_64 eng(5);
    std::normal_distribution<double> g(0.0, 1.0);
    f << "0.31,0.02\n";  // the truncated first record
    for (int i = 0; i < 5000; ++i) f << 0.01 * i << ',' << 0.1 * g(eng) << ',' << 0.2 * g(eng) << '\n';
  }
  const auto bad = run(csv.string() + " --channel c1 --unit dps --rate 100");
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(err_text().find(csv.string() + ":2: expected 2 fields, found 3"), std::string::npos) << err_text();
  EXPECT_NE(err_text().find("truncated first line"), std::string::npos) << err_text();
  const auto ok = run(csv.string() + " --skip-rows 1 --channel c1 --unit dps --rate 100 --json");
  ASSERT_EQ(ok.rc, 0) << err_text();
  EXPECT_EQ(nlohmann::json::parse(ok.out)["n"].get<int>(), 5000);
  const auto p = memsnav::test::run_memsnav("psd " + csv.string() + " --skip-rows 1 --channel c1 --unit dps --rate 100 --json",
                                            memsnav::test::Streams::stdout_only);
  ASSERT_EQ(p.rc, 0) << p.out;
  EXPECT_NEAR(nlohmann::json::parse(p.out)["rate_hz"].get<double>(), 100.0, 1e-9);
  fs::remove_all(d);
}
}  // namespace

namespace {
// A 10-bit counts recording at 100 Hz, 512 +- 3 counts, with `rail` every `every` samples from `first`.
void write_rail_csv(const fs::path& csv, int n, int every, int first, long rail, unsigned seed) {
  std::ofstream f(csv);
  std::mt19937_64 eng(seed);
  std::normal_distribution<double> g(0.0, 3.0);
  f << "# adc_bits: 10\nt_s,acc_x_counts\n";
  for (int i = 0; i < n; ++i) f << 0.01 * i << ',' << (i % every == first ? rail : 512 + std::lround(g(eng))) << '\n';
}

// Samples at an ADC rail enter the deviations but are counted: "clipped_samples" in --json and a note.
TEST(AllanCli, ClippedSamplesAreCountedAndNoted) {
  const fs::path d = tmpdir();
  const fs::path csv = d / "rail.csv";
  write_rail_csv(csv, 4000, 500, 7, 1023, 9);
  const auto o = run(csv.string() + " --channel acc_x_counts --json");
  ASSERT_EQ(o.rc, 0) << err_text();
  EXPECT_EQ(nlohmann::json::parse(o.out)["clipped_samples"].get<int>(), 8);
  EXPECT_NE(err_text().find("acc_x_counts: 8 of 4000 samples clipped"), std::string::npos) << err_text();
  fs::remove_all(d);
}

TEST(PsdCli, ClippedSamplesAreCountedAndNoted) {
  const fs::path d = tmpdir();
  const fs::path csv = d / "rail.csv";
  write_rail_csv(csv, 4096, 512, 3, 0, 11);
  const auto p = memsnav::test::run_memsnav("psd " + csv.string() + " --channel acc_x_counts --json",
                                            memsnav::test::Streams::separate);
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_EQ(nlohmann::json::parse(p.out)["clipped_samples"].get<int>(), 8) << p.out;
  EXPECT_NE(p.err.find("8 of 4096 samples clipped"), std::string::npos) << p.err;
  fs::remove_all(d);
}
}  // namespace
