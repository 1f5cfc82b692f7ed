// The one time-axis check and the one time-column list.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "expect_error.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"

using namespace memsnav;

namespace {
using memsnav::test::catch_input;
}  // namespace

TEST(TimeColumns, OneListWithScales) {
  const std::vector<std::string> a{"x", "time", "sec"};
  const auto t = find_time_column(a);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->name, "sec");  // "sec" is before "time" in the list of preference
  EXPECT_EQ(t->index, 2U);
  const auto ns = find_time_column({"acc_x_g", "t_ns"});
  ASSERT_TRUE(ns);
  EXPECT_DOUBLE_EQ(ns->ns_per_unit, 1.0);
  EXPECT_TRUE(find_time_column({"Time (s)", "Gyroscope X (deg/s)"}));
  EXPECT_FALSE(find_time_column({"acc_x_g", "gyro_x_dps"}));
  // Requested by name: the unit in the name sets the scale.
  const auto ms = find_time_column({"tick_ms", "a"}, "tick_ms");
  ASSERT_TRUE(ms);
  EXPECT_DOUBLE_EQ(ms->ns_per_unit, 1e6);
  EXPECT_FALSE(find_time_column({"a"}, "tick_ms"));
  EXPECT_NE(time_column_names().find("timestamp"), std::string::npos);
}

TEST(TimeAxisCheck, RefusesDuplicateNamingTheEarlierLine) {
  TimeAxisCheck c("f.csv", "t_s");
  c.push(0, 7);
  c.push(165'000'000, 8);
  const auto e = catch_input([&] { c.push(165'000'000, 9); });
  EXPECT_EQ(e.file(), "f.csv");
  EXPECT_EQ(e.line(), 9U);
  EXPECT_EQ(e.field(), "t_s");
  EXPECT_NE(e.message().find("duplicate timestamp 0.165 s, same as line 8"), std::string::npos) << e.what();
}

TEST(TimeAxisCheck, KeepsDuplicatesWhenAskedAndCountsThem) {
  TimeAxisOptions o;
  o.duplicates = TimeAxisOptions::Duplicates::keep;
  TimeAxisCheck c("f.csv", "Time (s)", o);
  c.push(0, 1);
  c.push(0, 2);
  c.push(10, 3);
  EXPECT_EQ(c.duplicates(), 1U);
  EXPECT_EQ(c.count(), 3U);
  EXPECT_THROW(c.push(5, 4), InputError);  // decreasing is still refused
}

TEST(TimeAxisCheck, RefusesBackwardsNonFiniteAndOutOfRange) {
  TimeAxisCheck c("f.csv", "sec");
  c.push_value(1.0, 1e9, 2);
  auto e = catch_input([&] { c.push_value(0.5, 1e9, 3); });
  EXPECT_NE(e.message().find("time goes backwards: 0.5 s after 1 s (line 2)"), std::string::npos) << e.what();
  EXPECT_EQ(e.field(), "sec");
  e = catch_input([&] { c.push_value(std::nan(""), 1e9, 4); });
  EXPECT_EQ(e.line(), 4U);
  EXPECT_NE(e.message().find("not a finite number"), std::string::npos);
  e = catch_input([&] { c.push_value(1e12, 1e9, 5); });
  EXPECT_EQ(e.line(), 5U);
  EXPECT_NE(e.message().find("out of range"), std::string::npos);
  e = catch_input([&] { c.push_value(std::numeric_limits<double>::infinity(), 1.0, 6); });
  EXPECT_EQ(e.line(), 6U);
}

TEST(TimeAxisCheck, RecordsGapsAsDataIncludingThoseInTheProbe) {
  TimeAxisOptions o;
  o.probe = 50;
  TimeAxisCheck c("f", "t_s", o);
  std::int64_t t = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    t += (i == 10 || i == 120) ? 100'000'000 : 10'000'000;  // 10 ms steps, two 100 ms gaps
    c.push(t, i + 1);
    if (i == 20) {
      EXPECT_FALSE(c.settled());
      EXPECT_TRUE(c.gaps().empty());
    }
  }
  EXPECT_TRUE(c.settled());
  ASSERT_EQ(c.gaps().size(), 2U);
  EXPECT_EQ(c.gaps()[0].line, 11U);
  EXPECT_EQ(c.gaps()[0].index, 10U);
  EXPECT_EQ(c.gaps()[0].dt_ns, 100'000'000);
  EXPECT_EQ(c.gaps()[1].line, 121U);
  EXPECT_EQ(c.median_dt_ns(), 10'000'000);
  EXPECT_EQ(c.gap_threshold_ns(), 30'000'000);  // 3 x the median (allan's policy)
  EXPECT_FALSE(c.bursty());
}

TEST(TimeAxisCheck, NominalIntervalSettlesAtOnceAndBurstyClocksAreNotGaps) {
  TimeAxisOptions o;
  o.nominal_dt_ns = 10'000'000;
  TimeAxisCheck c("f", "t_s", o);
  c.push(0, 1);
  EXPECT_TRUE(c.settled());
  c.push(60'000'000, 2);
  ASSERT_EQ(c.gaps().size(), 1U);

  // Bursts: 2 ms steps with a 30 ms catch-up (median << mean): not gaps.
  TimeAxisCheck b("f", "sec");
  std::int64_t t = 0;
  for (std::size_t i = 0; i < 1000; ++i) {
    t += (i % 5 == 4) ? 30'000'000 : 2'000'000;
    b.push(t, i + 1);
  }
  b.finish();
  EXPECT_TRUE(b.bursty());
  EXPECT_TRUE(b.gaps().empty());
}
