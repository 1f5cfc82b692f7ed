#include <gtest/gtest.h>

#include "memsnav/core/clipping.hpp"

namespace {

using memsnav::ClipCounter;
using memsnav::Frame;
using memsnav::Layout;
using memsnav::Unit;

Layout three() { return Layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}}; }

TEST(Clipping, CountsFramesAndChannelsAndListsTheFirst) {
  ClipCounter c(three());
  for (std::size_t i = 0; i < 30; ++i) {
    Frame f;
    f.t_ns = static_cast<std::int64_t>(i) * 1'000'000'000;
    if (i % 2 == 1) f.saturated = 1U;           // acc x on odd samples (15)
    if (i == 4) f.saturated = (1U << 2) | 1U;   // gyro and acc x together: one frame
    c.add(f);
  }
  const auto& s = c.summary();
  EXPECT_EQ(s.total, 30u);
  EXPECT_EQ(s.samples, 16u);
  EXPECT_EQ(s.per_channel[0], 16u);
  EXPECT_EQ(s.per_channel[1], 0u);
  EXPECT_EQ(s.per_channel[2], 1u);
  ASSERT_EQ(s.first_index.size(), memsnav::ClipSummary::kListed);
  EXPECT_EQ(s.first_index[0], 1u);
  EXPECT_EQ(s.first_index[2], 4u);
  EXPECT_EQ(s.first_t_ns[2], 4'000'000'000);
  EXPECT_EQ(s.describe(), "16 of 30 samples clipped (acc_x_counts 16, gyro_z_counts 1), first at t = 1 s (sample 2, counting from 1)");
}

TEST(Clipping, NoneSaysNothing) {
  ClipCounter c(three());
  c.add(Frame{});
  EXPECT_FALSE(c.summary().any());
  EXPECT_EQ(c.summary().describe(), "");
}

}  // namespace
