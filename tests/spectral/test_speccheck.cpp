// spec-check: the report's Tables 9-14 give exactly one FAIL; rules, boundaries, YAML errors,
// recordings front end on simulated test-bed files, and the CLI exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "cli_run.hpp"
#include "memsnav/app/spec_check.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/speccheck_measurements.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/speccheck/speccheck.hpp"
#include "scratch.hpp"

namespace sc = memsnav::speccheck;
namespace fs = std::filesystem;
using memsnav::sensor::MinTypMax;

namespace {
const std::string kReport = std::string(MEMSNAV_SOURCE_DIR) + "/data/report-2007/spec-measurements.yaml";

std::vector<sc::CheckLine> report_lines() {
  const auto f = memsnav::io::load_spec_measurements(kReport);
  const auto a = memsnav::io::load_profile(f.accelerometer_profile);
  const auto g = memsnav::io::load_profile(f.gyroscope_profile);
  return sc::evaluate(f.measurements, &a, &g);
}

const sc::CheckLine& find(const std::vector<sc::CheckLine>& v, const std::string& test, const std::string& dev,
                          const std::string& axis, const std::string& cond) {
  for (const auto& l : v)
    if (l.test == test && l.device == dev && l.axis == axis && (cond == "*" || l.condition == cond)) return l;
  throw std::runtime_error("line not found: " + test + " " + dev + " " + axis + " " + cond);
}

using memsnav::test::stdout_of;

fs::path tmpdir(const std::string& name) {
  static const memsnav::test::ScratchDir root("speccheck");
  const fs::path d = root / name;
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(SpecCheckReport, ExactlyOneFailAccel2YPlus1gPerPoint) {
  const auto lines = report_lines();
  const auto s = sc::summarize(lines);
  EXPECT_EQ(s.fail, 1u);
  int fails = 0;
  for (const auto& l : lines) {
    if (l.verdict == sc::Verdict::fail) {
      ++fails;
      EXPECT_EQ(l.test, "sensitivity, per point (6.7.3)");
      EXPECT_EQ(l.device, "accelerometer 2");
      EXPECT_EQ(l.axis, "Y");
      EXPECT_EQ(l.condition, "+1 g");
      EXPECT_NEAR(l.measured, 940.0, 1e-9);  // 3.45 - 2.51 V, 60 mV short of 1 V
    }
  }
  EXPECT_EQ(fails, 1);
  // Same axis by the 5.2.1 scale-factor formula: (3.45 - 1.47)/2 = 0.99 V/g, a PASS.
  const auto& sf = find(lines, "sensitivity, scale factor (5.2.1)", "accelerometer 2", "Y", "+-1 g");
  EXPECT_NEAR(sf.measured, 990.0, 1e-9);
  EXPECT_EQ(sf.verdict, sc::Verdict::pass);
  EXPECT_NEAR(sf.limits.min, 960.0, 1e-6);
  EXPECT_NEAR(sf.limits.max, 1040.0, 1e-6);
}

TEST(SpecCheckReport, EverythingElsePassesOrIsInfo) {
  const auto lines = report_lines();
  // Zero-g bias of both accelerometers (Tables 9-10) pass.
  for (const char* dev : {"accelerometer 1", "accelerometer 2"}) {
    for (const char* ax : {"X", "Y"}) {
      EXPECT_EQ(find(lines, "zero-g bias", dev, ax, "0 g").verdict, sc::Verdict::pass);
    }
  }
  EXPECT_NEAR(find(lines, "zero-g bias", "accelerometer 1", "X", "0 g").measured, 2.512, 1e-12);
  // Accelerometer 1 X: -1 g above 0 g, handled by orientation: both points pass, SF = 0.995 V/g.
  const auto& m1 = find(lines, "sensitivity, per point (6.7.3)", "accelerometer 1", "X", "-1 g");
  EXPECT_EQ(m1.verdict, sc::Verdict::pass);
  EXPECT_NEAR(m1.measured, 1000.0, 1e-9);
  EXPECT_NE(m1.note.find("reversed"), std::string::npos);
  EXPECT_NEAR(find(lines, "sensitivity, scale factor (5.2.1)", "accelerometer 1", "X", "+-1 g").measured, 995.0, 1e-9);
  // Accelerometer 2 Y -1 g sits exactly on the 1040 mV limit: a PASS, not a round-off FAIL.
  const auto& edge = find(lines, "sensitivity, per point (6.7.3)", "accelerometer 2", "Y", "-1 g");
  EXPECT_NEAR(edge.measured, 1040.0, 1e-9);
  EXPECT_EQ(edge.verdict, sc::Verdict::pass);
  // Gyro null (6.7.4): typ only -> INFO with the deviation; inside the +-300 mV envelope -> PASS.
  const auto& null = find(lines, "gyro null", "gyroscope", "Z", "0 deg/s");
  EXPECT_EQ(null.verdict, sc::Verdict::info);
  EXPECT_NEAR(null.measured, 2.57, 1e-12);
  EXPECT_NE(null.note.find("70.0 mV"), std::string::npos);
  EXPECT_EQ(find(lines, "gyro null envelope", "gyroscope", "Z", "0 deg/s").verdict, sc::Verdict::pass);
  // Table 13: (2.580146 - 2.603519) / -2 = 11.6865 mV/(deg/s), inside 11.25..13.75.
  const auto& gs = find(lines, "gyro sensitivity (rate table)", "gyroscope", "Z", "-2.000 deg/s");
  EXPECT_NEAR(gs.measured, 11.6865, 1e-9);
  EXPECT_EQ(gs.verdict, sc::Verdict::pass);
  // Table 14: -0.70 V and +0.78 V.
  EXPECT_NEAR(find(lines, "self-test response", "gyroscope", "Z", "ST1 0 -> 1").measured, -700.0, 1e-9);
  EXPECT_EQ(find(lines, "self-test response", "gyroscope", "Z", "ST1 0 -> 1").verdict, sc::Verdict::pass);
  EXPECT_EQ(find(lines, "self-test response", "gyroscope", "Z", "ST2 0 -> 1").verdict, sc::Verdict::pass);
  for (const auto& l : lines) {
    if (!(l.device == "accelerometer 2" && l.axis == "Y" && l.condition == "+1 g" && l.test.find("per point") != std::string::npos)) {
      EXPECT_NE(l.verdict, sc::Verdict::fail) << l.test << " " << l.device << " " << l.axis << " " << l.condition;
    }
  }
}

TEST(SpecCheckRules, JudgeWithinBoundariesAndSignedLimits) {
  EXPECT_EQ(sc::judge_within(2.6, MinTypMax{2.4, 2.5, 2.6}), sc::Verdict::pass);
  EXPECT_EQ(sc::judge_within(2.61, MinTypMax{2.4, 2.5, 2.6}), sc::Verdict::fail);
  EXPECT_EQ(sc::judge_within(-0.7, MinTypMax{-0.4, -0.66, -1.0}), sc::Verdict::pass);  // either order
  EXPECT_EQ(sc::judge_within(-0.3, MinTypMax{-1.0, -0.66, -0.4}), sc::Verdict::fail);
  EXPECT_EQ(sc::judge_within(5.0, MinTypMax{sc::kNaN, 2.5, sc::kNaN}), sc::Verdict::info);
  EXPECT_EQ(sc::judge_within(std::nan(""), MinTypMax{0.0, 1.0, 2.0}), sc::Verdict::fail);
  EXPECT_TRUE(sc::straddles(2.59, 0.02, MinTypMax{2.4, 2.5, 2.6}));
  EXPECT_FALSE(sc::straddles(2.5, 0.02, MinTypMax{2.4, 2.5, 2.6}));
  EXPECT_FALSE(sc::straddles(2.5, sc::kNaN, MinTypMax{2.4, 2.5, 2.6}));
}

TEST(SpecCheckRules, MeanEstimateWidensForCorrelatedSamples) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> w(20000), ar(20000);
  double y = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = nd(rng);
    y = 0.9 * y + nd(rng);
    ar[i] = y;
  }
  const auto ew = sc::mean_estimate(w);
  EXPECT_NEAR(ew.half_width_95, 1.96 / std::sqrt(20000.0), 0.05 * 1.96 / std::sqrt(20000.0));
  const auto ea = sc::mean_estimate(ar);
  // AR(1) rho = 0.9: n_eff = n * 0.1 / 1.9.
  EXPECT_NEAR(ea.n_eff, 20000.0 * 0.1 / 1.9, 0.1 * 20000.0 * 0.1 / 1.9);
  const auto f = sc::fit_line(std::vector<double>{0, 1, 2, 3}, std::vector<double>{1, 3, 5, 7});
  EXPECT_NEAR(f.slope, 2.0, 1e-12);
  EXPECT_NEAR(f.intercept, 1.0, 1e-12);
}

TEST(SpecCheckYaml, ErrorsNameLineAndKey) {
  const std::string head = "format_version: 1\ntype: spec-measurements\n";
  try {
    memsnav::io::parse_spec_measurements(head + "zero_g:\n  - {device: a, axis: X, mean_V: 2.5, bogus: 1}\n", "t.yaml");
    FAIL() << "no error";
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.line(), 4u);
    EXPECT_EQ(e.field(), "zero_g[0].bogus");
  }
  try {
    memsnav::io::parse_spec_measurements(head + "gyro_null:\n  - {device: g, null_V: abc}\n", "t.yaml");
    FAIL() << "no error";
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.field(), "gyro_null[0].null_V");
  }
  EXPECT_THROW(memsnav::io::parse_spec_measurements(head + "one_g:\n  - {device: a, axis: X, zero_g_V: 2.5, plus_g_V: 3.5}\n", "t"),
               memsnav::InputError);  // minus_g_V missing
  EXPECT_THROW(memsnav::io::parse_spec_measurements("format_version: 1\ntype: profile\n", "t"), memsnav::InputError);
  EXPECT_THROW(memsnav::io::parse_spec_measurements(head + "gyro_rate:\n  - {device: g, null_V: 2.5, rate_V: 2.6, rate_dps: 0}\n", "t"),
               memsnav::InputError);
}

TEST(SpecCheckCli, ReportMeasurementsExitOneWithJson) {
  int rc = 0;
  const std::string out = stdout_of("spec-check --measurements " + kReport + " --json", rc);
  EXPECT_EQ(rc, 1);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["summary"]["fail"], 1);
  EXPECT_FALSE(j["all_pass"].get<bool>());
  const std::string table = stdout_of("spec-check --measurements " + kReport, rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(table.find("FAIL"), std::string::npos);
  EXPECT_NE(table.find("1 FAIL"), std::string::npos);
  stdout_of("spec-check --measurements /nonexistent.yaml", rc);
  EXPECT_EQ(rc, 2);
}

// ---- simulated test-bed recordings ----
namespace {
struct SimUnit {
  double acc_zero_V[2] = {2.51, 2.47};
  double acc_sens_V_per_g[2] = {1.00, 0.985};
  double gyro_null_V = 2.53;
  double gyro_sens_V_per_dps = 0.0124;
  double noise_V = 0.006;  // rms per sample, > 1 LSB so the ADC dithers
};

// Writes t_s, acc_x_counts, acc_y_counts, gyro_z_counts (+gyro_temp_counts) at 1/0.165 Hz.
void write_rec(const fs::path& p, const SimUnit& u, double gx, double gy, double rate_dps, std::size_t n, unsigned seed,
               double T0_degC = 25.0, double T1_degC = 25.0, double acc_tc_V_per_K = 0.0, bool temp = false) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, u.noise_V);
  const double vpc = 5.0 / 1023.0;
  std::ofstream f(p);
  f << "# memsnav-recording: 1\n# adc_bits: 10\nt_s,acc_x_counts,acc_y_counts,gyro_z_counts" << (temp ? ",gyro_temp_counts" : "")
    << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double T = T0_degC + (T1_degC - T0_degC) * static_cast<double>(i) / static_cast<double>(n - 1);
    const double dT = T - 25.0;
    auto c = [&](double V) { return std::lround(std::clamp(V / vpc, 0.0, 1023.0)); };
    f << 0.165 * static_cast<double>(i) << "," << c(u.acc_zero_V[0] + u.acc_sens_V_per_g[0] * gx + acc_tc_V_per_K * dT + nd(rng))
      << "," << c(u.acc_zero_V[1] + u.acc_sens_V_per_g[1] * gy + acc_tc_V_per_K * dT + nd(rng)) << ","
      << c(u.gyro_null_V + u.gyro_sens_V_per_dps * rate_dps + nd(rng));
    if (temp) f << "," << c(2.50 + 0.0084 * (T + 273.15 - 298.0) + 0.2 * nd(rng));
    f << "\n";
  }
}
}  // namespace

TEST(SpecCheckRecordings, SimulatedTestBedRecoversWhatWasPutIn) {
  const auto d = tmpdir("rec");
  SimUnit u;
  write_rec(d / "zero.csv", u, 0, 0, 0, 2000, 1);
  write_rec(d / "px.csv", u, 1, 0, 0, 1000, 2);
  write_rec(d / "mx.csv", u, -1, 0, 0, 1000, 3);
  write_rec(d / "py.csv", u, 0, 1, 0, 1000, 4);
  write_rec(d / "my.csv", u, 0, -1, 0, 1000, 5);
  write_rec(d / "rate.csv", u, 0, 0, 30.0, 1000, 6);
  write_rec(d / "sweep.csv", u, 0, 0, 0, 3000, 7, 20.0, 45.0, 0.0004, true);
  const auto tb = memsnav::io::load_testbed("testbed-2007");
  using memsnav::app::OneGFile;
  memsnav::app::SpecCheckRequest in;
  in.zero_g = d / "zero.csv";
  in.plus_g = {{OneGFile::Axis::detect, d / "px.csv"}, {OneGFile::Axis::y, d / "py.csv"}};  // x detected, y given
  in.minus_g = {{OneGFile::Axis::x, d / "mx.csv"}, {OneGFile::Axis::detect, d / "my.csv"}};
  in.rate_table = {{30.0, d / "rate.csv"}};
  in.temp_sweep = d / "sweep.csv";
  const auto m = memsnav::app::measure_from_recordings(tb, in);
  ASSERT_EQ(m.zero_g.size(), 2u);
  // 0 g means within their 95 % intervals (+ half an LSB of quantisation bias allowance).
  EXPECT_NEAR(m.zero_g[0].mean_V, 2.51, m.zero_g[0].conf_V + 0.0025);
  EXPECT_NEAR(m.zero_g[1].mean_V, 2.47, m.zero_g[1].conf_V + 0.0025);
  const auto lines = sc::evaluate(m, &tb.accelerometer, &tb.gyroscope);
  const auto& sfx = find(lines, "sensitivity, scale factor (5.2.1)", "accelerometer", "X", "+-1 g");
  EXPECT_NEAR(sfx.measured, 1000.0, 3.0);
  EXPECT_GT(sfx.confidence, 0.0);
  EXPECT_NEAR(find(lines, "sensitivity, scale factor (5.2.1)", "accelerometer", "Y", "+-1 g").measured, 985.0, 3.0);
  const auto& gs = find(lines, "gyro sensitivity (rate table)", "gyroscope", "Z", "30.000 deg/s");
  EXPECT_NEAR(gs.measured, 12.4, 0.1);
  EXPECT_EQ(gs.verdict, sc::Verdict::pass);
  // Noise: 6 mV rms white at 6.06 Hz behind... the simulation adds white noise after the filter, so
  // the as-measured density is sigma*sqrt(2/fs) in V, i.e. 3.45 mV/sqrt(Hz) = 3517 ug/sqrt(Hz).
  bool saw_noise = false;
  for (const auto& n : m.noise) {
    if (n.axis == "X") {
      saw_noise = true;
      EXPECT_NE(n.note.find("quantisation floor"), std::string::npos);
    }
  }
  EXPECT_TRUE(saw_noise);
  // Tempco: 0.4 mV/K on 1 V/g = 0.4 mg/K (inside +-0.8).
  const auto& tc = find(lines, "zero-g tempco", "accelerometer", "X", "*");
  EXPECT_NEAR(tc.measured, 0.4, 0.1);  // mg/degC
  EXPECT_EQ(tc.verdict, sc::Verdict::pass);
  EXPECT_EQ(sc::summarize(lines).fail, 2u);  // the simulated noise is 30x the datasheet density: noise X, Y fail
  fs::remove_all(d);
}

TEST(SpecCheckRecordings, LowSensitivityFailsAndBadInputsAreNamed) {
  const auto d = tmpdir("bad");
  SimUnit u;
  u.acc_sens_V_per_g[0] = 0.90;
  write_rec(d / "zero.csv", u, 0, 0, 0, 500, 1);
  write_rec(d / "px.csv", u, 1, 0, 0, 500, 2);
  write_rec(d / "mx.csv", u, -1, 0, 0, 500, 3);
  int rc = 0;
  const std::string out = stdout_of("spec-check --testbed testbed-2007 --zero-g " + (d / "zero.csv").string() + " --plus-g x=" +
                                  (d / "px.csv").string() + " --minus-g x=" + (d / "mx.csv").string() + " --json",
                              rc);
  EXPECT_EQ(rc, 1);
  const auto j = nlohmann::json::parse(out);
  bool sf_fail = false;
  for (const auto& l : j["lines"])
    if (l["test"] == "sensitivity, scale factor (5.2.1)" && l["axis"] == "X") sf_fail = l["verdict"] == "FAIL";
  EXPECT_TRUE(sf_fail);
  // +1 g without -1 g (a usage error naming the missing option), and a malformed count.
  const auto lone = memsnav::test::run_memsnav("spec-check --testbed testbed-2007 --zero-g " + (d / "zero.csv").string() +
                                               " --plus-g x=" + (d / "px.csv").string());
  EXPECT_EQ(lone.rc, 64);
  EXPECT_NE(lone.out.find("--minus-g: axis x has only one of +1 g / -1 g"), std::string::npos) << lone.out;
  {
    std::ofstream f(d / "broken.csv");
    f << "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n0,512,512,512\n0.165,51x,512,512\n";
  }
  stdout_of("spec-check --testbed testbed-2007 --zero-g " + (d / "broken.csv").string(), rc);
  EXPECT_EQ(rc, 2);
  {
    std::ofstream f(d / "dup.csv");
    f << "t_s,acc_x_counts\n0,512\n0,513\n0.3,512\n";
  }
  try {
    memsnav::io::SeriesReadOptions so;
    so.channel = "acc_x_counts";
    memsnav::io::read_series(d / "dup.csv", so);
    FAIL() << "no error";
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_NE(std::string(e.what()).find("duplicated"), std::string::npos);
  }
  fs::remove_all(d);
}

// Every result says how many samples were clipped and where: a count at the ADC rail (1023 of a 10-bit
// converter) is not a measurement, and spec-check names the recording and the channel, text and --json.
TEST(SpecCheckRecordings, ClippedSamplesAreCountedPerRecordingInTextAndJson) {
  const auto d = tmpdir("clip");
  SimUnit u;
  write_rec(d / "zero.csv", u, 0, 0, 0, 400, 1);
  write_rec(d / "still.csv", u, 0, 0, 0, 400, 2);
  // Three samples of the still recording's acc_y at the top rail, at rows 10, 11 and 200.
  {
    std::ifstream in(d / "still.csv");
    std::string all, line;
    std::size_t row = 0;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] != '#' && line[0] != 't') {
        if (row == 10 || row == 11 || row == 200) {
          const auto a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
          line = line.substr(0, b + 1) + "1023" + line.substr(c);
        }
        ++row;
      }
      all += line + "\n";
    }
    std::ofstream(d / "still.csv") << all;
  }
  const std::string args = "spec-check --testbed testbed-2007 --zero-g " + (d / "zero.csv").string() + " --still " +
                           (d / "still.csv").string();
  int rc = 0;
  const auto j = nlohmann::json::parse(stdout_of(args + " --json", rc));
  ASSERT_TRUE(j.contains("clipped_samples")) << j.dump();
  EXPECT_EQ(j["clipped_samples"], 3);
  ASSERT_EQ(j["recordings"].size(), 2u);
  for (const auto& r : j["recordings"]) {
    const bool still = r["file"].get<std::string>().find("still.csv") != std::string::npos;
    EXPECT_EQ(r["clipped"]["samples"], still ? 3 : 0) << r.dump();
    EXPECT_EQ(r["clipped"]["of"], 400) << r.dump();
    if (!still) continue;
    EXPECT_EQ(r["clipped"]["per_channel"]["acc_y_counts"], 3) << r.dump();
    EXPECT_FALSE(r["clipped"]["per_channel"].contains("acc_x_counts")) << r.dump();
    ASSERT_EQ(r["clipped"]["first"].size(), 3u);
    EXPECT_EQ(r["clipped"]["first"][0]["index"], 10);
    EXPECT_NEAR(r["clipped"]["first"][2]["t_s"].get<double>(), 0.165 * 200, 1e-9);
  }
  const std::string text = stdout_of(args, rc);
  EXPECT_NE(text.find("still.csv: 3 of 400 samples clipped (acc_y_counts 3), first at t = 1.65 s (sample 11"),
            std::string::npos) << text;
  EXPECT_EQ(text.find("zero.csv:"), std::string::npos) << text;
  // No clipped sample: said so, with what was read.
  const std::string clean = stdout_of("spec-check --testbed testbed-2007 --zero-g " + (d / "zero.csv").string(), rc);
  EXPECT_NE(clean.find("Clipped samples: none (400 samples in 1 recording(s))"), std::string::npos) << clean;
  fs::remove_all(d);
}
