// `--method NAME` through the CLI: process and experiment with the planar navigator, the default
// staying legacy, and an unknown name giving exit 2 with every accepted name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;
using memsnav::test::Streams;

namespace {
const fs::path kGoldenRun = fs::path(MEMSNAV_SOURCE_DIR) / "tests/legacy/data/golden";
}

TEST(CliMethod, ProcessPlanarWritesItsTrackAndLegacyIsUnchanged) {
  const memsnav::test::ScratchDir d("nav-process");
  auto r = run_memsnav("process '" + kGoldenRun.string() + "' --method planar --out '" + (d / "p").string() + "' --json",
                       Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "planar");
  EXPECT_EQ(j["samples"], 60);
  EXPECT_TRUE(fs::exists(d / "p" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(d / "p" / "xposition.txt"));
  std::ifstream in(d / "p" / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,x_m,y_m,z_m,yaw_deg");
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 60U);
  r = run_memsnav("process '" + kGoldenRun.string() + "' --out '" + (d / "l").string() + "' --json", Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto l = nlohmann::json::parse(r.out);
  EXPECT_EQ(l["method"], "legacy");
  EXPECT_EQ(l["x_m"].get<double>(), 4.319301804467115);  // docs/pipeline.md, unchanged
  EXPECT_NE(l["x_m"].get<double>(), j["x_m"].get<double>());
  // Heading is the integral of the same rates: legacy's rectangle rule and planar's trapezoid differ
  // only by half the first and last samples' rotation.
  EXPECT_NEAR(l["heading_deg"].get<double>(), j["heading_deg"].get<double>(), 5.0);
  // Text mode names the method and the track.
  r = run_memsnav("process '" + kGoldenRun.string() + "' --method planar --out '" + (d / "t").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Trajectory written to"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(60 samples, method planar)"), std::string::npos) << r.out;
}

TEST(CliMethod, ProcessUnknownMethodIsAUsageErrorListingTheNavigators) {
  const memsnav::test::ScratchDir d("nav-nosuch");
  const auto r = run_memsnav("process '" + kGoldenRun.string() + "' --method nosuch --out '" + (d / "o").string() + "'");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_EQ(r.out.rfind("--method: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("legacy, planar"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "o" / "trajectory.csv"));
}

TEST(CliMethod, ExperimentPlanarEqualsItsOldNameModern) {
  auto p = run_memsnav("experiment stationary --runs 3 --seed 4 --method planar --json", Streams::stdout_only);
  ASSERT_EQ(p.rc, 0) << p.out;
  auto m = run_memsnav("experiment stationary --runs 3 --seed 4 --method modern --json", Streams::stdout_only);
  ASSERT_EQ(m.rc, 0) << m.out;
  auto l = run_memsnav("experiment stationary --runs 3 --seed 4 --json", Streams::stdout_only);
  ASSERT_EQ(l.rc, 0) << l.out;
  auto jp = nlohmann::json::parse(p.out), jm = nlohmann::json::parse(m.out), jl = nlohmann::json::parse(l.out);
  EXPECT_EQ(jp["summary"]["method"], "planar");
  EXPECT_EQ(jm["summary"]["method"], "modern");
  for (auto* j : {&jp, &jm, &jl}) (*j)["summary"].erase("method");
  EXPECT_EQ(jp["summary"], jm["summary"]);  // one navigator behind both names
  EXPECT_NE(jp["summary"], jl["summary"]);
  EXPECT_TRUE(jp["summary"]["mean_abs_x_m"].is_number());
}

TEST(CliMethod, ExperimentUnknownMethodListsEveryName) {
  const auto r = run_memsnav("experiment stationary --runs 2 --method nosuch");
  EXPECT_EQ(r.rc, 64) << r.out;  // a bad command line
  for (const char* n : {"legacy", "legacy-threshold", "recal-50", "modern", "planar"})
    EXPECT_NE(r.out.find(n), std::string::npos) << n << ": " << r.out;
}
