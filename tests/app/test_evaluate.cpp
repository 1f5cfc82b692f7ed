// app::evaluate and `memsnav evaluate`: per-file metrics against a reference, the summary statistics,
// a PyShoe trial's own reference and published error, and request errors.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "memsnav/app/evaluate.hpp"
#include "scratch.hpp"

using namespace memsnav;

namespace {
const std::string kPyShoe = std::string(MEMSNAV_SHARED_DATA_DIR) + "/pyshoe-vicon/2017-11-22-11-22-03.mat";
}  // namespace

TEST(Evaluate, TrackAgainstItsOwnTrajectoryFileHasZeroArmseAndStatsOverFiles) {
  const test::ScratchDir d("evaluate-self");
  const auto traj = d / "t.csv";
  auto r = test::run_memsnav("navigate '" + memsnav::test::sample_run_csv().string() + "' --method planar --trajectory '" + traj.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  r = test::run_memsnav("evaluate '" + memsnav::test::sample_run_csv().string() + "' '" + memsnav::test::sample_run_csv().string() + "' --method planar --reference '" +
                            traj.string() + "' --reference '" + traj.string() + "' --json",
                        test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "planar");
  ASSERT_EQ(j["files"].size(), 2U);
  EXPECT_NEAR(j["files"][0]["armse_2d_m"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["files"][0]["final_error_xy_m"].get<double>(), 0.0, 1e-9);
  const double rts = j["files"][0]["return_to_start_m"].get<double>();
  EXPECT_GT(rts, 0.0);
  EXPECT_NEAR(j["files"][0]["return_to_start_percent"].get<double>(),
              100.0 * rts / j["files"][0]["distance_travelled_m"].get<double>(), 1e-9);
  EXPECT_EQ(j["summary"]["return_to_start_m"]["n"], 2);
  EXPECT_DOUBLE_EQ(j["summary"]["return_to_start_m"]["mean"].get<double>(), rts);
  EXPECT_DOUBLE_EQ(j["summary"]["return_to_start_m"]["median"].get<double>(), rts);
  EXPECT_DOUBLE_EQ(j["summary"]["return_to_start_m"]["p95"].get<double>(), rts);
  // The text table names its units.
  r = test::run_memsnav("evaluate '" + memsnav::test::sample_run_csv().string() + "' --method planar", test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("rts (m)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("return_to_start_m (m)"), std::string::npos) << r.out;
}

TEST(Evaluate, PyShoeTrialCarriesItsReferenceAndThePublishersError) {
  app::EvaluateRequest q;
  q.sources = {kPyShoe};
  q.navigate.method = "zupt-ins";
  const auto res = app::evaluate(q);
  ASSERT_EQ(res.rows.size(), 1U);
  const auto& row = res.rows[0];
  EXPECT_EQ(row.reference, kPyShoe);
  ASSERT_TRUE(row.armse_2d_m);
  EXPECT_GT(*row.armse_2d_m, 0.0);
  ASSERT_TRUE(row.published_armse_m);
  EXPECT_NEAR(*row.published_armse_m, 0.032, 0.0005);  // index.csv: trial_error_1_shoe
  EXPECT_EQ(row.samples, 6490U);                       // index.csv: n
}

TEST(Evaluate, RequestErrorsNameTheField) {
  app::EvaluateRequest q;
  q.navigate.method = "planar";
  try {
    (void)app::evaluate(q);
    FAIL();
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "sources");
  }
  q.sources = {memsnav::test::sample_run_csv().string(), memsnav::test::sample_run_csv().string()};
  q.references = {memsnav::test::sample_run_csv().string()};
  try {
    (void)app::evaluate(q);
    FAIL();
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "references");
  }
  const auto r = test::run_memsnav("evaluate '" + memsnav::test::sample_run_csv().string() + "' '" + memsnav::test::sample_run_csv().string() + "' --method planar --reference '" +
                                   memsnav::test::sample_run_csv().string() + "'");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_NE(r.out.find("--reference"), std::string::npos) << r.out;
}
