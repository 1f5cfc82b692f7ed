// app::navigate and `memsnav navigate`: the JSON summary, the trajectory file, the figure, and the bad
// inputs (too few channels, a rate that does not match the timestamps, all-clipped data, an unknown
// method), each refused with the file and the field named and no output left behind.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "memsnav/app/navigate.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/nav/evaluation.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace memsnav;

namespace {


std::vector<std::vector<double>> read_csv(const fs::path& p, std::string& header) {
  std::ifstream in(p);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string tok;
    while (std::getline(ss, tok, ',')) r.push_back(std::stod(tok));
    rows.push_back(r);
  }
  return rows;
}

// A 3-axis recording in SI units: still, then moving forward, n samples at rate_hz; clipped counts
// columns are not involved (physical units).
void write_si_recording(const fs::path& p, std::size_t n, double rate_hz, bool with_gyro = true) {
  std::ofstream o(p);
  o << "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2" << (with_gyro ? ",gyro_x_radps,gyro_y_radps,gyro_z_radps" : "") << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    const double ax = t > 1.0 && t < 2.0 ? 0.5 : 0.0;
    o << t << "," << ax << ",0,-9.80665";
    if (with_gyro) o << ",0,0,0.01";
    o << "\n";
  }
}

}  // namespace

TEST(Navigate, JsonHasTheSummaryFieldsAndAgreesWithTheTrajectoryFile) {
  const test::ScratchDir d("navigate-json");
  const auto traj = d / "t.csv";
  const auto r =
      test::run_memsnav("navigate '" + memsnav::test::sample_run_csv().string() + "' --method planar --json --trajectory '" + traj.string() + "'",
                        test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k :
       {"method", "samples", "duration_s", "final_position_m", "distance_travelled_m", "stance_fraction", "steps"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["method"], "planar");
  ASSERT_TRUE(j["final_position_m"].is_array());
  ASSERT_EQ(j["final_position_m"].size(), 3U);
  std::string header;
  const auto rows = read_csv(traj, header);
  EXPECT_EQ(header, "t_s,x_m,y_m,z_m,yaw_deg");
  ASSERT_EQ(rows.size(), j["samples"].get<std::size_t>());
  // The file's last row is the final position; its time span is duration_s; its path length the distance.
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(rows.back()[k + 1], j["final_position_m"][k].get<double>(), 1e-12);
  EXPECT_NEAR(rows.back()[0] - rows.front()[0], j["duration_s"].get<double>(), 1e-9);
  std::vector<Eigen::Vector3d> p;
  for (const auto& row : rows) p.emplace_back(row[1], row[2], row[3]);
  EXPECT_NEAR(nav::distance_travelled_m(p), j["distance_travelled_m"].get<double>(), 1e-9);
  EXPECT_GT(j["distance_travelled_m"].get<double>(), 0.0);
  // The same run through the app function directly.
  app::NavigateRequest q;
  q.source = memsnav::test::sample_run_csv().string();
  q.method = "planar";
  const auto res = app::navigate(q);
  EXPECT_EQ(res.samples, rows.size());
  ASSERT_EQ(res.track.size(), rows.size());
  EXPECT_DOUBLE_EQ(res.final_position_m.x(), j["final_position_m"][0].get<double>());
  EXPECT_DOUBLE_EQ(res.track.yaw_deg.back(), rows.back()[4]);
}

TEST(Navigate, TextOutputCarriesUnits) {
  const auto r = test::run_memsnav("navigate '" + memsnav::test::sample_run_csv().string() + "' --method planar", test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Final position: x = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" m, y = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" deg (clockwise"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" Hz)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Distance travelled: "), std::string::npos) << r.out;
}

TEST(Navigate, StillFlagsGiveStanceFractionAndSteps) {
  // A foot-like record at 200 Hz: 1 s still, then five 0.4 s swings (the foot pitching and accelerating)
  // each followed by 0.6 s of stance.
  const test::ScratchDir d("navigate-steps");
  const auto f = d / "steps.csv";
  constexpr int kSteps = 5;
  {
    std::ofstream o(f);
    o << "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps\n";
    const double rate = 200.0;
    for (int i = 0; i < static_cast<int>((1.0 + kSteps * 1.0 + 0.5) * rate); ++i) {
      const double t = i / rate;
      const double phase = t - 1.0 - std::floor(t - 1.0);  // 0..1 within a step
      const bool swing = t >= 1.0 && t < 1.0 + kSteps && phase < 0.4;
      const double w = swing ? 4.0 * std::sin(units::kPi * phase / 0.4) : 0.0;
      const double a = swing ? 6.0 * std::sin(2.0 * units::kPi * phase / 0.4) : 0.0;
      o << t << "," << a << ",0," << -9.80665 + 0.5 * std::abs(a) << ",0," << w << ",0\n";
    }
  }
  app::NavigateRequest q;
  q.source = f.string();
  q.method = "zupt-ins";
  const auto res = app::navigate(q);
  ASSERT_TRUE(res.stance_fraction);
  std::size_t still = 0, swings = 0;
  std::int64_t move_start = -1;
  for (std::size_t i = 0; i < res.track.size(); ++i) {
    still += res.track.still[i] ? 1U : 0U;
    if (i > 0 && res.track.still[i - 1] && !res.track.still[i]) move_start = res.track.t_ns[i];
    const bool ends = res.track.still[i] || i + 1 == res.track.size();
    if (ends && move_start >= 0) {
      if (res.track.t_ns[i] - move_start >= 100'000'000) ++swings;
      move_start = -1;
    }
  }
  EXPECT_DOUBLE_EQ(*res.stance_fraction, static_cast<double>(still) / static_cast<double>(res.samples));
  ASSERT_TRUE(res.steps);
  EXPECT_EQ(*res.steps, swings);
  EXPECT_EQ(*res.steps, static_cast<std::size_t>(kSteps));
  EXPECT_GT(*res.stance_fraction, 0.5);
  EXPECT_LT(*res.stance_fraction, 0.85);
  EXPECT_FALSE(res.track.detector_statistic.empty()) << "zupt-ins reports its detector";
  EXPECT_EQ(res.track.detector_statistic.size(), res.track.size());
}

TEST(Navigate, TooFewChannelsNamesTheFileAndTheMissingChannel) {
  const test::ScratchDir d("navigate-channels");
  const auto f = d / "acc_only.csv";
  write_si_recording(f, 200, 100.0, false);
  const auto r =
      test::run_memsnav("navigate '" + f.string() + "' --method planar --trajectory '" + (d / "t.csv").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find(f.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gyro_z"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "t.csv"));
  app::NavigateRequest q;
  q.source = f.string();
  q.method = "planar";
  try {
    (void)app::navigate(q);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.string());
    EXPECT_EQ(e.field().rfind("gyro_z", 0), 0U) << e.what();
  }
}

TEST(Navigate, RateThatDoesNotMatchTheTimestampsIsRefused) {
  const test::ScratchDir d("navigate-rate");
  const auto f = d / "imu.csv";
  write_si_recording(f, 400, 100.0);
  auto r = test::run_memsnav("navigate '" + f.string() + "' --method planar --rate 200 --trajectory '" +
                             (d / "t.csv").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("field 't_s'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("100 Hz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("200 Hz"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "t.csv"));
  // The right rate, or one within the tolerance, is accepted; so is a rate given in the configuration.
  r = test::run_memsnav("navigate '" + f.string() + "' --method planar --rate 101");
  EXPECT_EQ(r.rc, 0) << r.out;
  { std::ofstream(d / "rate.yaml") << "rate_hz: 50\n"; }
  r = test::run_memsnav("navigate '" + f.string() + "' --method planar --config '" + (d / "rate.yaml").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("50 Hz"), std::string::npos) << r.out;
}

TEST(Navigate, AllClippedDataIsRefused) {
  const test::ScratchDir d("navigate-clipped");
  const auto f = d / "clipped.csv";
  {
    std::ofstream o(f);
    o << "# memsnav-recording: 1\n# profile: testbed-2007\n# adc_bits: "
         "10\nt_s,acc_x_counts,acc_y_counts,gyro_z_counts\n";
    for (int i = 0; i < 60; ++i) o << i * 0.1 << "," << (i % 2 ? 1023 : 0) << ",512,1023\n";
  }
  const auto r =
      test::run_memsnav("navigate '" + f.string() + "' --method planar --trajectory '" + (d / "t.csv").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("clipped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("field 'acc_x_counts'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "t.csv"));
}

TEST(Navigate, UnknownMethodIsAUsageErrorNamingTheOption) {
  const auto r = test::run_memsnav("navigate '" + memsnav::test::sample_run_csv().string() + "' --method no-such-method");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_NE(r.out.find("--method"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("legacy"), std::string::npos) << "lists the navigators: " << r.out;
  app::NavigateRequest q;
  q.source = memsnav::test::sample_run_csv().string();
  q.method = "no-such-method";
  try {
    (void)app::navigate(q);
    FAIL();
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "method");
  }
}

TEST(Navigate, ReferenceMetricsOfTheTrackAgainstItselfTurnedAreZero) {
  // The reference is the navigator's own track turned by 30 deg and moved: the aligned ARMSE is 0.
  app::NavigateRequest q;
  q.source = memsnav::test::sample_run_csv().string();
  q.method = "planar";
  const auto first = app::navigate(q);
  io::ReferenceTrack ref;
  ref.file = "turned copy";
  ref.frame = "navigation frame (x initial forward, z down)";
  const double a = 0.5235987755982988, c = std::cos(a), s = std::sin(a);
  for (std::size_t i = 0; i < first.track.size(); ++i) {
    const auto& p = first.track.p_nb_n[i];
    ref.t_ns.push_back(first.track.t_ns[i]);
    ref.p_m.emplace_back(3.0 + c * p.x() - s * p.y(), -2.0 + s * p.x() + c * p.y(), p.z());
  }
  q.reference = ref;
  const auto res = app::navigate(q);
  ASSERT_TRUE(res.reference);
  EXPECT_EQ(res.reference->points, first.samples);
  EXPECT_NEAR(res.reference->armse.armse_m, 0.0, 1e-9);
  EXPECT_NEAR(res.reference->armse.rotation_rad, a, 1e-9);
}

TEST(Navigate, PlotIsWrittenWhenGnuplotIsThere) {
  ASSERT_TRUE(io::gnuplot_available()) << "gnuplot-nox is a dependency (scripts/deps.sh)";
  const test::ScratchDir d("navigate-plot");
  const auto png = d / "nav.png";
  const auto r = test::run_memsnav("navigate '" + memsnav::test::sample_run_csv().string() + "' --method planar --plot '" + png.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 1000U);
}
