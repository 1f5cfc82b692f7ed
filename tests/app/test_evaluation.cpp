// The evaluation metrics (nav/evaluation.hpp) on hand-computed tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "memsnav/core/units.hpp"
#include "memsnav/nav/evaluation.hpp"

using namespace memsnav;
using Eigen::Vector3d;

TEST(Evaluation, DistanceTravelled3dAndHorizontal) {
  const std::vector<Vector3d> p{{0, 0, 0}, {3, 4, 0}, {3, 4, 12}};
  EXPECT_DOUBLE_EQ(nav::distance_travelled_m(p), 17.0);
  EXPECT_DOUBLE_EQ(nav::distance_travelled_xy_m(p), 5.0);
  EXPECT_DOUBLE_EQ(nav::distance_travelled_m({Vector3d(1, 2, 3)}), 0.0);
}

TEST(Evaluation, ReturnToStartErrorAndPercentOfDistance) {
  // Legs 6 m, 8 m and 9 m ((-5.4, -7.2)); the end is 1 m (0.6, 0.8) from the start, 0.5 m below it.
  const std::vector<Vector3d> p{{0, 0, 0}, {6, 0, 0}, {6, 8, 0}, {0.6, 0.8, 0}, {0.6, 0.8, 0.5}};
  const auto r = nav::return_to_start(p);
  EXPECT_NEAR(r.error_xy_m, 1.0, 1e-12);
  EXPECT_NEAR(r.error_m, std::sqrt(1.25), 1e-12);
  EXPECT_NEAR(r.distance_m, 23.5, 1e-12);
  ASSERT_TRUE(r.percent_of_distance);
  EXPECT_NEAR(*r.percent_of_distance, 100.0 * std::sqrt(1.25) / 23.5, 1e-10);
  EXPECT_FALSE(nav::return_to_start({Vector3d::Zero()}).percent_of_distance);
  EXPECT_THROW(nav::return_to_start({}), std::invalid_argument);
}

TEST(Evaluation, PairTracksInterpolatesTheEstimateAtReferenceTimes) {
  const std::vector<std::int64_t> et{0, 10, 20};
  const std::vector<Vector3d> ep{{0, 0, 0}, {1, 0, 0}, {3, 0, 0}};
  const std::vector<std::int64_t> rt{-5, 5, 15, 20, 25};
  const std::vector<Vector3d> rp(5, Vector3d(7, 7, 7));
  const auto pr = nav::pair_tracks(et, ep, rt, rp);
  ASSERT_EQ(pr.est.size(), 3U);
  EXPECT_DOUBLE_EQ(pr.est[0].x(), 0.5);
  EXPECT_DOUBLE_EQ(pr.est[1].x(), 2.0);
  EXPECT_DOUBLE_EQ(pr.est[2].x(), 3.0);
  EXPECT_EQ(pr.index, (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(pr.t_ns, (std::vector<std::int64_t>{5, 15, 20}));
  EXPECT_THROW(nav::pair_tracks(et, {Vector3d::Zero()}, rt, rp), std::invalid_argument);
}

TEST(Evaluation, ArmseRemovesOffsetAndRotatesAtTheFirstPointBeyondTheAlignDistance) {
  // The estimate goes along +y from (5, 5); the reference along +x from (0, 0): the same track turned
  // by -90 deg and moved, so the aligned error is 0.
  const std::vector<Vector3d> ref{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::vector<Vector3d> est{{5, 5, 1}, {5, 6, 1}, {5, 7, 1}};
  const auto r = nav::armse_2d(est, ref);
  EXPECT_TRUE(r.aligned);
  EXPECT_EQ(r.align_index, 1U);
  EXPECT_NEAR(r.rotation_rad, -units::kPi / 2.0, 1e-12);
  EXPECT_NEAR(r.armse_m, 0.0, 1e-12);
  EXPECT_EQ(r.points, 3U);
}

TEST(Evaluation, ArmseIsTheMeanOfThePerPointRmsOverTheTwoAxes) {
  const std::vector<Vector3d> ref{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  const std::vector<Vector3d> est{{0, 0, 0}, {1, 0, 0}, {2, 0.2, 0}, {3, -0.4, 0}};
  const auto r = nav::armse_2d(est, ref);
  EXPECT_EQ(r.align_index, 1U);
  EXPECT_NEAR(r.rotation_rad, 0.0, 1e-15);
  // (0 + 0 + sqrt(0.04 / 2) + sqrt(0.16 / 2)) / 4
  EXPECT_NEAR(r.armse_m, (std::sqrt(0.02) + std::sqrt(0.08)) / 4.0, 1e-12);
  EXPECT_NEAR(r.final_error_xy_m, 0.4, 1e-12);
}

TEST(Evaluation, ArmseWithoutAnAlignmentPointDoesNotRotate) {
  const std::vector<Vector3d> ref{{0, 0, 0}, {0, 0.5, 0}};
  const std::vector<Vector3d> est{{0, 0, 0}, {0.5, 0, 0}};
  const auto r = nav::armse_2d(est, ref);
  EXPECT_FALSE(r.aligned);
  EXPECT_EQ(r.rotation_rad, 0.0);
  EXPECT_NEAR(r.armse_m, std::sqrt(0.5 / 2.0) / 2.0, 1e-12);  // (0 + sqrt((0.25 + 0.25) / 2)) / 2
  EXPECT_THROW(nav::armse_2d(est, {Vector3d::Zero()}), std::invalid_argument);
  EXPECT_THROW(nav::armse_2d({}, {}), std::invalid_argument);
}

TEST(Evaluation, StillHeadingDriftCountsOnlyStillIntervalsAndWraps) {
  const std::vector<std::int64_t> t{0, 1'000'000'000, 2'000'000'000, 3'000'000'000, 4'000'000'000};
  // Still 0-2 s: +2 deg in 2 s = 60 deg/min. The move (2 -> 10 deg) is not drift.
  EXPECT_NEAR(*nav::still_heading_drift_deg_per_min(t, {0, 1, 2, 10, 11}, {true, true, true, false, true}), 60.0,
              1e-12);
  // 179 -> -179 deg is +2 deg, not -358.
  EXPECT_NEAR(*nav::still_heading_drift_deg_per_min(t, {179, -179, -177, 0, 0}, {true, true, true, false, false}),
              120.0, 1e-9);
  EXPECT_FALSE(nav::still_heading_drift_deg_per_min(t, {0, 1, 2, 3, 4}, {false, true, false, true, false}));
}

TEST(Evaluation, CourseDriftIsTheSlopeOfTheAngleErrorOverTime) {
  // Reference along +x, one metre a minute; the estimate's course turns 2 deg more each minute.
  std::vector<std::int64_t> t;
  std::vector<Vector3d> est, ref;
  for (int i = 0; i < 5; ++i) {
    t.push_back(std::int64_t{i} * 60'000'000'000);
    ref.emplace_back(i, 0, 0);
    const double a = units::deg_to_rad(2.0 * i);
    est.emplace_back(i * std::cos(a), i * std::sin(a), 0);
  }
  EXPECT_NEAR(*nav::course_drift_deg_per_min(t, est, ref), 2.0, 1e-9);
  EXPECT_FALSE(nav::course_drift_deg_per_min({t[0], t[1]}, {est[0], est[1]}, {ref[0], ref[1]}));
}

TEST(Evaluation, TableStatsMeanMedianP95LeaveOutNan) {
  const auto s = nav::table_stats({4, 1, 100, 3, std::numeric_limits<double>::quiet_NaN(), 2});
  EXPECT_EQ(s.n, 5U);
  EXPECT_DOUBLE_EQ(s.mean, 22.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_NEAR(s.p95, 4.0 + 0.8 * 96.0, 1e-12);  // position 0.95 * 4 = 3.8
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_EQ(nav::table_stats({}).n, 0U);
  EXPECT_DOUBLE_EQ(nav::table_stats({2, 4}).median, 3.0);
  EXPECT_THROW(nav::quantile_sorted({}, 0.5), std::invalid_argument);
  EXPECT_THROW(nav::quantile_sorted({1.0}, 1.5), std::invalid_argument);
}
