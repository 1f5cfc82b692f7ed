#include <gtest/gtest.h>

#include <stdexcept>

#include "memsnav/core/debounce.hpp"

namespace memsnav {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(Debouncer, BouncyPressGivesOnePressAtTheFirstEdge) {
  Debouncer d(20 * kMs);
  // Press at 100 ms with 4 bounces within 3 ms, then held.
  d.input(100 * kMs, true);
  d.input(101 * kMs, false);
  d.input(102 * kMs, true);
  d.input(102 * kMs + 500'000, false);
  d.input(103 * kMs, true);
  EXPECT_FALSE(d.update(110 * kMs));            // not settled yet
  ASSERT_TRUE(d.deadline_ns());
  EXPECT_EQ(*d.deadline_ns(), 123 * kMs);        // hold after the last edge
  EXPECT_FALSE(d.update(123 * kMs - 1));
  const auto e = d.update(123 * kMs);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->level);
  EXPECT_EQ(e->t_ns, 100 * kMs);
  EXPECT_TRUE(d.level());
  EXPECT_FALSE(d.update(500 * kMs));             // reported once
  EXPECT_FALSE(d.deadline_ns());
}

TEST(Debouncer, GlitchShorterThanHoldIsIgnored) {
  Debouncer d(10 * kMs);
  d.input(0, true);
  d.input(2 * kMs, false);  // back to the settled level
  EXPECT_FALSE(d.deadline_ns());
  EXPECT_FALSE(d.update(50 * kMs));
  EXPECT_FALSE(d.level());
}

TEST(Debouncer, PressAndReleaseAreSeparateEdges) {
  Debouncer d(5 * kMs);
  d.input(10 * kMs, true);
  const auto press = d.update(15 * kMs);
  ASSERT_TRUE(press);
  EXPECT_TRUE(press->level);
  d.input(40 * kMs, false);
  d.input(41 * kMs, true);   // release bounce
  d.input(42 * kMs, false);
  EXPECT_FALSE(d.update(46 * kMs));
  const auto release = d.update(47 * kMs);
  ASSERT_TRUE(release);
  EXPECT_FALSE(release->level);
  EXPECT_EQ(release->t_ns, 40 * kMs);
}

TEST(Debouncer, LateBurstAfterQuietGlitchTakesItsOwnOnset) {
  Debouncer d(10 * kMs);
  d.input(0, true);
  d.input(1 * kMs, false);    // glitch, settled stays false
  d.input(100 * kMs, true);   // a real press much later
  const auto e = d.update(110 * kMs);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->t_ns, 100 * kMs);
}

TEST(Debouncer, ZeroHoldCountsEveryChangeAndInitialLevelIsKept) {
  Debouncer d(0, true);
  EXPECT_TRUE(d.level());
  d.input(5, true);  // same level: nothing
  EXPECT_FALSE(d.update(5));
  d.input(7, false);
  const auto e = d.update(7);
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->level);
  EXPECT_EQ(e->t_ns, 7);
}

TEST(Debouncer, RefusesNegativeHoldAndTimeGoingBack) {
  EXPECT_THROW(Debouncer(-1), std::invalid_argument);
  Debouncer d(kMs);
  d.input(10, true);
  EXPECT_THROW(d.input(9, false), std::invalid_argument);
}

}  // namespace
}  // namespace memsnav
