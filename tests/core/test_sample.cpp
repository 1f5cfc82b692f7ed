#include <gtest/gtest.h>

#include "memsnav/core/error.hpp"
#include "memsnav/core/sample.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav;

TEST(Sample, UnitFromChannelName) {
  EXPECT_EQ(unit_from_channel_name("acc_x_counts"), Unit::counts);
  EXPECT_EQ(unit_from_channel_name("gyro_z_dps"), Unit::dps);
  EXPECT_EQ(unit_from_channel_name("temp_degC"), Unit::degC);
  EXPECT_FALSE(unit_from_channel_name("accx").has_value());
  EXPECT_FALSE(unit_from_channel_name("acc_x_furlongs").has_value());
}

TEST(Sample, LayoutFind) {
  Layout l{{{"t", Unit::unitless}, {"gyro_z_dps", Unit::dps}}};
  EXPECT_EQ(l.find("gyro_z_dps"), 1U);
  EXPECT_FALSE(l.find("nope").has_value());
}

TEST(Time, SecondsRoundTrip) {
  EXPECT_EQ(seconds_to_ns(0.165), 165'000'000);
  EXPECT_DOUBLE_EQ(ns_to_seconds(1'500'000'000), 1.5);
  EXPECT_THROW(seconds_to_ns(std::nan("")), std::invalid_argument);
}

TEST(Units, Conversions) {
  EXPECT_DOUBLE_EQ(units::g_to_mps2(1.0), 9.80665);
  EXPECT_NEAR(units::deg_to_rad(180.0), units::kPi, 1e-15);
  EXPECT_NEAR(units::deg_per_sqrt_h_to_rad_per_sqrt_s(60.0), units::deg_to_rad(1.0), 1e-15);
}

TEST(InputError, NamesFileLineField) {
  InputError e("accelx.txt", 12, "accelx", "not a number: 'abc'");
  EXPECT_STREQ(e.what(), "accelx.txt:12: field 'accelx': not a number: 'abc'");
  EXPECT_EQ(e.line(), 12U);
}
