// Golden tests: tests/legacy/data/golden is a 60-sample legacy folder (jittered 0.165 s sampling, a
// clockwise turn, forward/right pushes, noise); expected/ and expected-threshold/ hold the eight
// intermediate files and final.txt computed independently by plain Python:
//   python3 tests/legacy/data/make_golden.py tests/legacy/data
// (final X, Y, G: 4.319301804467129 m, 4.322365101765733 m, 12.850359569892461 deg; with
//  --threshold 0.15: 3.9869982595685807 m, 3.633494377628087 m.)
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>

#include "legacy_test_util.hpp"
#include "memsnav/io/legacy_folder.hpp"

namespace {

namespace fs = std::filesystem;
using memsnav::test::read_numbers;
using memsnav::test::read_text;
using memsnav::test::run_cli;
using memsnav::test::ScratchDir;

const fs::path kGolden = fs::path(MEMSNAV_SOURCE_DIR) / "tests/legacy/data/golden";

// |a - b| <= 1e-9 * max(1, |b|): Python and C++ differ only in how times are parsed (float seconds vs
// exact ns), a few ulp.
void expect_same_numbers(const fs::path& got, const fs::path& want) {
  const auto g = read_numbers(got), w = read_numbers(want);
  ASSERT_EQ(g.size(), w.size()) << got;
  ASSERT_FALSE(w.empty());
  for (std::size_t i = 0; i < w.size(); ++i)
    ASSERT_NEAR(g[i], w[i], 1e-9 * std::max(1.0, std::fabs(w[i]))) << got << " line " << i + 1;
}

void copy_inputs(const fs::path& to) {
  for (const char* f : {"timing.txt", "accelx.txt", "accely.txt", "gyro.txt", "cal.txt"})
    fs::copy_file(kGolden / f, to / f);
}

TEST(Golden, AllIntermediateFilesMatchIndependentComputation) {
  ScratchDir out("golden_lib");
  const auto r = memsnav::io::process_legacy_folder(kGolden, out.path(), {});
  const auto fin = read_numbers(kGolden / "expected/final.txt");
  ASSERT_EQ(fin.size(), 4u);
  EXPECT_NEAR(r.x_m, fin[0], 1e-9);
  EXPECT_NEAR(r.y_m, fin[1], 1e-9);
  EXPECT_NEAR(r.heading_deg, fin[2], 1e-9);
  EXPECT_EQ(r.samples, 60u);
  for (const char* f : memsnav::io::legacy_files::kOutputs) expect_same_numbers(out.path() / f, kGolden / "expected" / f);
  // Per-sample files have N lines, per-interval files N-1.
  EXPECT_EQ(read_numbers(out.path() / "gyrocal.txt").size(), 60u);
  EXPECT_EQ(read_numbers(out.path() / "positiong.txt").size(), 59u);
}

// Written numbers are the shortest round-trip form: the last line of xposition.txt parses back to
// exactly the returned X.
TEST(Golden, OutputsRoundTripExactly) {
  ScratchDir out("golden_rt");
  const auto r = memsnav::io::process_legacy_folder(kGolden, out.path(), {});
  auto last = [](const fs::path& p) {
    std::string s = read_text(p);
    s.pop_back();
    const std::string tok = s.substr(s.rfind('\n') + 1);
    double v = 0;
    std::from_chars(tok.data(), tok.data() + tok.size(), v);
    return v;
  };
  EXPECT_EQ(last(out.path() / "xposition.txt"), r.x_m);
  EXPECT_EQ(last(out.path() / "yposition.txt"), r.y_m);
  EXPECT_EQ(last(out.path() / "positiong.txt"), r.heading_deg);
}

TEST(Golden, CliJsonAndThreshold) {
  ScratchDir out("golden_cli");
  const auto r = run_cli("process '" + kGolden.string() + "' --out '" + out.path().string() + "' --json", out.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 6u);  // exactly method, x_m, y_m, heading_deg, samples, clipped
  EXPECT_EQ(j.at("method"), "legacy");  // the default navigator
  const auto fin = read_numbers(kGolden / "expected/final.txt");
  EXPECT_NEAR(j.at("x_m").get<double>(), fin[0], 1e-9);
  EXPECT_NEAR(j.at("y_m").get<double>(), fin[1], 1e-9);
  EXPECT_NEAR(j.at("heading_deg").get<double>(), fin[2], 1e-9);
  EXPECT_EQ(j.at("samples").get<int>(), 60);
  EXPECT_EQ(j.at("clipped").at("of").get<int>(), 60);
  EXPECT_FALSE(fs::exists(kGolden / "xposition.txt"));  // --out respected: nothing in the input

  const auto t = run_cli("process '" + kGolden.string() + "' --out '" + out.path().string() + "' --threshold 0.15",
                         out.path());
  ASSERT_EQ(t.status, 0) << t.err;
  // Terminal output in the report's spirit, units on every number.
  EXPECT_NE(t.out.find("Final position: X = 3.987 m, Y = 3.63349 m, heading = 12.85 deg (60 samples)"),
            std::string::npos)
      << t.out;
  for (const char* f : memsnav::io::legacy_files::kOutputs)
    expect_same_numbers(out.path() / f, kGolden / "expected-threshold" / f);
}

// --calibrate-first N: bias = mean volts of the first N samples (hand: mean of the counts * 5/1023).
TEST(Golden, CalibrateFirstWithoutCalFile) {
  ScratchDir d("golden_calfirst");
  copy_inputs(d.path());
  fs::remove(d.path() / "cal.txt");
  memsnav::io::LegacyProcessOptions o;
  o.calibrate_first = 10;
  memsnav::legacy::Bias b;
  memsnav::io::BiasSource src{};
  const auto r = memsnav::io::process_legacy_folder(d.path(), d.path(), o, &b, &src);
  EXPECT_EQ(src, memsnav::io::BiasSource::first_samples);
  auto mean10 = [](const fs::path& p) {
    const auto v = read_numbers(p);
    return std::accumulate(v.begin(), v.begin() + 10, 0.0) / 10.0 * 5.0 / 1023.0;
  };
  EXPECT_NEAR(b.acc_x_V, mean10(d.path() / "accelx.txt"), 1e-12);
  EXPECT_NEAR(b.acc_y_V, mean10(d.path() / "accely.txt"), 1e-12);
  EXPECT_NEAR(b.gyro_V, mean10(d.path() / "gyro.txt"), 1e-12);
  // The first 10 samples are the stationary part: their bias-removed volts average to zero.
  const auto cal = read_numbers(d.path() / "accelxcal.txt");
  EXPECT_NEAR(std::accumulate(cal.begin(), cal.begin() + 10, 0.0), 0.0, 1e-12);
  EXPECT_EQ(r.samples, 60u);
  EXPECT_FALSE(fs::exists(d.path() / "cal.txt"));  // process never invents a cal.txt
  const auto cli = run_cli("process '" + d.path().string() + "' --calibrate-first 10 --json", d.path());
  ASSERT_EQ(cli.status, 0) << cli.err;
  EXPECT_NEAR(nlohmann::json::parse(cli.out).at("x_m").get<double>(), r.x_m, 1e-12);
}

// One 5.2.7 case end to end through files and the CLI (units of test_validation.cpp: --vref 10.23 gives
// 0.01 V/count, --gyro-sf 0.01 gives 1 count = 1 deg/s): turn 30 deg, move a0 = 0.980665 m forward ->
// X = a0 cos30 = 0.8492808026 m, Y = a0 sin30 = 0.4903325 m.
TEST(Golden, ValidationCaseThroughCli) {
  ScratchDir d("golden_527");
  using memsnav::test::write_text;
  write_text(d.path() / "timing.txt", "0\n1\n2\n3\n");
  write_text(d.path() / "accelx.txt", "512\n522\n502\n512\n");
  write_text(d.path() / "accely.txt", "512\n512\n512\n512\n");
  write_text(d.path() / "gyro.txt", "542\n512\n512\n512\n");
  write_text(d.path() / "cal.txt", "5.12\n5.12\n5.12\n");
  const auto r = run_cli("process '" + d.path().string() + "' --vref 10.23 --gyro-sf 0.01 --json", d.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("x_m").get<double>(), 0.8492808026022665, 1e-9);
  EXPECT_NEAR(j.at("y_m").get<double>(), 0.4903325, 1e-9);
  EXPECT_NEAR(j.at("heading_deg").get<double>(), 30.0, 1e-9);
  EXPECT_EQ(j.at("samples").get<int>(), 4);
  const auto X = read_numbers(d.path() / "xposition.txt");
  ASSERT_EQ(X.size(), 3u);
  EXPECT_NEAR(X[0], 0.0, 1e-9);  // interval 0 only turns
}

}  // namespace

namespace {
// --testbed testbed-2007 gives the report's constants (10 bits, 5 V, 1.000 V/g, 12.5 mV/(deg/s)), so the
// golden answer again; an explicit --gyro-sf overrides the profile (0.025 V/(deg/s) halves the heading).
TEST(Golden, TestbedProfileSuppliesConstants) {
  ScratchDir out("golden_tb");
  const std::string base = "process '" + kGolden.string() + "' --out '" + out.path().string() + "' --json --testbed testbed-2007";
  const auto r = run_cli(base, out.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto fin = read_numbers(kGolden / "expected/final.txt");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("x_m").get<double>(), fin[0], 1e-9);
  EXPECT_NEAR(j.at("heading_deg").get<double>(), fin[2], 1e-9);
  const auto h = run_cli(base + " --gyro-sf 0.025", out.path());
  ASSERT_EQ(h.status, 0) << h.err;
  EXPECT_NEAR(nlohmann::json::parse(h.out).at("heading_deg").get<double>(), fin[2] / 2, 1e-9);
  EXPECT_EQ(run_cli(base + "-no-such-profile", out.path()).status, 2);
}
}  // namespace
