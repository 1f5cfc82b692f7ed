// read_channels / ChannelStream: chosen channels, SI conversion only for physical units, saturation
// bits, lines and gaps per row, blocks equal to the whole read.
#include <gtest/gtest.h>

#include <cmath>

#include "io_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/channels.hpp"

using namespace memsnav;
using memsnav::test::write_file;

TEST(ReadChannels, SiForPhysicalUnitsCountsMarked) {
  const auto p = write_file("ch.csv",
                            "# adc_bits: 10\nt_s,acc_x_counts,gyro_z_dps,acc_y_g,temp_degC\n"
                            "0,1023,90,1,25\n0.01,512,-90,0.5,26\n");
  io::ChannelSelection sel;
  sel.channels = {"gyro_z_dps", "acc_x_counts", "temp_degC", "acc_y_g"};
  sel.values = io::ChannelSelection::Values::si;
  const io::ChannelData d = io::read_channels(p.string(), sel);
  ASSERT_EQ(d.channels.size(), 4U);
  EXPECT_EQ(d.channels[0].unit, Unit::radps);
  EXPECT_TRUE(d.channels[0].converted);
  EXPECT_NEAR(d.data.values[0][0], units::dps_to_radps(90.0), 1e-15);
  EXPECT_TRUE(d.channels[1].needs_calibration);
  EXPECT_FALSE(d.channels[1].converted);
  EXPECT_EQ(d.channels[1].quantity, Quantity::acceleration);
  EXPECT_DOUBLE_EQ(d.data.values[1][0], 1023);
  EXPECT_DOUBLE_EQ(d.data.values[2][1], 26 + 273.15);
  EXPECT_DOUBLE_EQ(d.data.values[3][1], 0.5 * units::kStandardGravity);
  // Saturation bit of the selected index (acc_x_counts is selected channel 1).
  EXPECT_EQ(d.data.saturated[0], 1U << 1);
  EXPECT_EQ(d.data.saturated[1], 0U);
  EXPECT_EQ(d.data.line[1], 4U);
  EXPECT_EQ(d.data.t_ns[1], 10'000'000);

  sel.values = io::ChannelSelection::Values::file_unit;
  const io::ChannelData raw = io::read_channels(p.string(), sel);
  EXPECT_DOUBLE_EQ(raw.data.values[0][0], 90.0);
  EXPECT_EQ(raw.channels[0].unit, Unit::dps);

  sel.channels = {"nope"};
  try {
    io::read_channels(p.string(), sel);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "nope");
    EXPECT_NE(e.message().find("gyro_z_dps"), std::string::npos);
  }
}

TEST(ChannelStream, BlocksMatchWholeReadAndGapsAreMarked) {
  std::string text = "t_s,x_mps2\n";
  double t = 0.0;
  for (int i = 0; i < 1000; ++i) {
    t += i == 700 ? 1.0 : 0.01;  // one 1 s gap before row 700
    text += std::to_string(t) + "," + std::to_string(i) + "\n";
  }
  const auto p = write_file("gap.csv", text);
  io::SourceOptions o;
  o.time.probe = 100;
  const io::ChannelData whole = io::read_channels(p.string(), {}, o);
  ASSERT_EQ(whole.data.rows(), 1000U);
  ASSERT_EQ(whole.gaps.size(), 1U);
  EXPECT_EQ(whole.gaps[0].index, 700U);
  ASSERT_EQ(whole.data.gap_before.size(), 1U);
  EXPECT_EQ(whole.data.gap_before[0], 700U);
  EXPECT_EQ(whole.stats.time_gaps, 1U);
  EXPECT_EQ(whole.stats.frames, 1000U);

  io::ChannelStream s(p.string(), {}, o);
  io::ChannelColumns b;
  std::size_t rows = 0;
  std::vector<std::size_t> gaps;
  while (s.next_block(b, 64)) {
    EXPECT_LE(b.rows(), 64U);
    for (std::size_t g : b.gap_before) gaps.push_back(rows + g);
    for (std::size_t r = 0; r < b.rows(); ++r) EXPECT_DOUBLE_EQ(b.values[0][r], whole.data.values[0][rows + r]);
    rows += b.rows();
  }
  EXPECT_EQ(rows, 1000U);
  EXPECT_EQ(gaps, std::vector<std::size_t>{700});
  EXPECT_EQ(s.rows(), 1000U);
}

TEST(ChannelStream, GapInsideTheProbeIsStillMarked) {
  std::string text = "t_s,x_g\n";
  double t = 0.0;
  for (int i = 0; i < 300; ++i) {
    t += i == 5 ? 0.5 : 0.01;
    text += std::to_string(t) + ",1\n";
  }
  const auto p = write_file("gap_early.csv", text);
  io::ChannelStream s(p.string(), {});
  io::ChannelColumns b;
  ASSERT_TRUE(s.next_block(b, 10));
  ASSERT_EQ(b.gap_before.size(), 1U);
  EXPECT_EQ(b.gap_before[0], 5U);
}
