// Timing statistics: rate, jitter, gaps and dropped frames of a stream of (time, sequence) pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "memsnav/core/timing_stats.hpp"

using namespace memsnav;

TEST(TimingStats, EvenStreamHasItsRateAndNoJitter) {
  TimingStats t;
  for (std::uint64_t i = 0; i < 101; ++i) t.add(static_cast<std::int64_t>(i) * 10'000'000, i);  // 100 Hz
  const auto s = t.summary();
  EXPECT_EQ(s.frames, 101U);
  EXPECT_DOUBLE_EQ(s.duration_s, 1.0);
  EXPECT_NEAR(s.rate_hz, 100.0, 1e-9);
  EXPECT_NEAR(s.interval_mean_s, 0.01, 1e-12);
  EXPECT_NEAR(s.interval_std_s, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.interval_min_s, 0.01);
  EXPECT_DOUBLE_EQ(s.interval_max_s, 0.01);
  EXPECT_EQ(s.gaps, 0U);
  EXPECT_EQ(s.sequence_gaps, 0U);
  EXPECT_EQ(s.dropped_frames, 0U);
  EXPECT_NEAR(s.gap_threshold_s, 0.015, 1e-12);
}

// The report's clock: 0.165 s +- 1 ms with occasional 0.26 s steps (gaps), measured against an
// independent two-pass computation of the same numbers.
TEST(TimingStats, ReportClockJitterAndGapsMatchTwoPassComputation) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> jitter(0.0, 1e-3);
  std::vector<std::int64_t> t{0};
  std::vector<std::size_t> gap_at;
  for (std::size_t i = 1; i < 500; ++i) {
    double dt = 0.165 + jitter(rng);
    if (i % 97 == 0) {
      dt = 0.26;
      gap_at.push_back(i);
    }
    t.push_back(t.back() + static_cast<std::int64_t>(std::llround(dt * 1e9)));
  }
  TimingStats ts;
  for (std::size_t i = 0; i < t.size(); ++i) ts.add(t[i], i);
  const auto s = ts.summary();
  double sum = 0, mn = 1e9, mx = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double d = static_cast<double>(t[i] - t[i - 1]) * 1e-9;
    sum += d;
    mn = std::min(mn, d);
    mx = std::max(mx, d);
  }
  const double mean = sum / static_cast<double>(t.size() - 1);
  double ss = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double d = static_cast<double>(t[i] - t[i - 1]) * 1e-9 - mean;
    ss += d * d;
  }
  EXPECT_NEAR(s.interval_mean_s, mean, 1e-12);
  EXPECT_NEAR(s.interval_std_s, std::sqrt(ss / static_cast<double>(t.size() - 2)), 1e-9);
  EXPECT_DOUBLE_EQ(s.interval_min_s, mn);
  EXPECT_DOUBLE_EQ(s.interval_max_s, mx);
  EXPECT_NEAR(s.rate_hz, static_cast<double>(t.size() - 1) / (static_cast<double>(t.back()) * 1e-9), 1e-9);
  ASSERT_EQ(s.gaps, gap_at.size());
  ASSERT_EQ(s.gap_list.size(), gap_at.size());
  for (std::size_t k = 0; k < gap_at.size(); ++k) {
    EXPECT_EQ(s.gap_list[k].t_ns, t[gap_at[k]]);
    EXPECT_EQ(s.gap_list[k].interval_ns, 260'000'000);
  }
  EXPECT_GT(s.interval_std_s, 0.5e-3);  // the jitter is seen
}

TEST(TimingStats, GapInsideTheReferenceWindowIsStillCounted) {
  TimingOptions o;
  o.reference_intervals = 8;
  TimingStats ts(o);
  std::int64_t t = 0;
  for (std::uint64_t i = 0; i < 20; ++i) {
    ts.add(t, i);
    t += (i == 2) ? 50'000'000 : 10'000'000;  // the interval after frame 2 is a gap
  }
  const auto s = ts.summary();
  EXPECT_EQ(s.gaps, 1U);
  ASSERT_EQ(s.gap_list.size(), 1U);
  EXPECT_EQ(s.gap_list[0].t_ns, 70'000'000);
  EXPECT_EQ(s.gap_list[0].interval_ns, 50'000'000);
}

TEST(TimingStats, ShortStreamJudgedAgainstItsOwnMean) {
  TimingStats ts;  // fewer frames than reference_intervals
  ts.add(0, 0);
  ts.add(10, 1);
  ts.add(20, 2);
  ts.add(100, 3);
  const auto s = ts.summary();
  EXPECT_EQ(s.gaps, 1U);
  EXPECT_NEAR(s.reference_interval_s, 33e-9, 1e-18);
}

TEST(TimingStats, NominalIntervalFixesTheThreshold) {
  TimingOptions o;
  o.nominal_interval_ns = 100;
  o.gap_factor = 2.0;
  TimingStats ts(o);
  const std::int64_t times[] = {0, 100, 250, 450, 550};
  for (std::uint64_t i = 0; i < 5; ++i) ts.add(times[i], i);
  const auto s = ts.summary();
  EXPECT_EQ(s.gaps, 0U);  // 200 is not > 2 x 100
  EXPECT_DOUBLE_EQ(s.gap_threshold_s, 200e-9);
}

TEST(TimingStats, SequenceJumpsCountDroppedFramesAndResets) {
  TimingStats ts;
  const std::uint64_t seqs[] = {5, 6, 9, 10, 20, 0, 1};
  for (std::size_t i = 0; i < 7; ++i) ts.add(static_cast<std::int64_t>(i) * 1000, seqs[i]);
  const auto s = ts.summary();
  EXPECT_EQ(s.sequence_gaps, 2U);
  EXPECT_EQ(s.dropped_frames, 2U + 9U);
  EXPECT_EQ(s.sequence_resets, 1U);
}

TEST(TimingStats, GapListIsCappedButCountGoesOn) {
  TimingOptions o;
  o.nominal_interval_ns = 10;
  o.max_listed_gaps = 3;
  TimingStats ts(o);
  std::int64_t t = 0;
  for (std::uint64_t i = 0; i < 10; ++i) {
    ts.add(t, i);
    t += 100;
  }
  const auto s = ts.summary();
  EXPECT_EQ(s.gaps, 9U);
  EXPECT_EQ(s.gap_list.size(), 3U);
}

TEST(TimingStats, EmptyAndSingleFrame) {
  TimingStats ts;
  EXPECT_EQ(ts.summary().frames, 0U);
  EXPECT_EQ(ts.summary().rate_hz, 0.0);
  ts.add(42, 0);
  const auto s = ts.summary();
  EXPECT_EQ(s.frames, 1U);
  EXPECT_EQ(s.first_t_ns, 42);
  EXPECT_EQ(s.rate_hz, 0.0);
  EXPECT_EQ(s.gaps, 0U);
}
