// The one unit parser: every suffix the readers accepted before it existed (recordings, allan_io,
// speccheck_series) maps to the same unit, and unit_info's SI factors agree with core/units.hpp.
#include <gtest/gtest.h>

#include <cmath>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav;

TEST(UnitParser, CoversEverySuffixTheOldReadersAccepted) {
  // core/sample.cpp's old set.
  const std::pair<const char*, Unit> recording[] = {
      {"a_counts", Unit::counts}, {"a_V", Unit::V},     {"a_mV", Unit::mV},   {"a_g", Unit::g},
      {"a_mps2", Unit::mps2},     {"a_dps", Unit::dps}, {"a_radps", Unit::radps}, {"a_degC", Unit::degC},
      {"a_K", Unit::K},           {"a_deg", Unit::deg}, {"a_rad", Unit::rad},  {"a_m", Unit::m}};
  for (const auto& [name, u] : recording) EXPECT_EQ(unit_from_channel_name(name), u) << name;
  // allan_io's allan_unit: dps radps rad_s mps2 mg g counts mV V.
  EXPECT_EQ(unit_from_channel_name("gyro_x_rad_s"), Unit::radps);
  EXPECT_EQ(unit_from_channel_name("acc_x_mg"), Unit::mg);
  // speccheck_series' unit_suffix_of: ... C (as in the MPU6050's temp_C).
  EXPECT_EQ(unit_from_channel_name("temp_C"), Unit::degC);
  // New units.
  EXPECT_EQ(unit_from_channel_name("acc_x_ug"), Unit::ug);
  EXPECT_EQ(unit_from_channel_name("mag_x_uT"), Unit::uT);
  EXPECT_EQ(unit_from_channel_name("mag_x_gauss"), Unit::gauss);
  EXPECT_EQ(unit_from_channel_name("t_ns"), Unit::ns);
  EXPECT_EQ(unit_from_channel_name("baro_Pa"), Unit::Pa);
  // Units in parentheses (x-io NGIMU header).
  EXPECT_EQ(unit_from_channel_name("Gyroscope X (deg/s)"), Unit::dps);
  EXPECT_EQ(unit_from_channel_name("Accelerometer X (g)"), Unit::g);
  EXPECT_EQ(unit_from_channel_name("Time (s)"), Unit::s);
  // Not units.
  EXPECT_FALSE(unit_from_channel_name("accx").has_value());
  EXPECT_FALSE(unit_from_channel_name("acc_x_furlongs").has_value());
  EXPECT_FALSE(unit_from_channel_name("mag_x").has_value());
  EXPECT_FALSE(unit_from_channel_name("Gyroscope X (furlongs)").has_value());
}

TEST(UnitParser, SuffixRoundTripsForEveryUnit) {
  for (int i = 0; i <= static_cast<int>(Unit::T); ++i) {
    const Unit u = static_cast<Unit>(i);
    if (u == Unit::unitless) continue;
    const std::string name = "ch_" + std::string(unit_suffix(u));
    EXPECT_EQ(unit_from_channel_name(name), u) << name;
    EXPECT_EQ(unit_from_string(unit_suffix(u)), u);
    EXPECT_EQ(unit_info(u).unit, u);
  }
  EXPECT_EQ(unit_from_string("deg/s"), Unit::dps);
  EXPECT_EQ(unit_from_string(" m/s^2 "), Unit::mps2);
  EXPECT_FALSE(unit_from_string("parsec").has_value());
}

TEST(UnitInfo, SiFactorsAgreeWithUnitsHeader) {
  EXPECT_DOUBLE_EQ(unit_info(Unit::g).si_factor, units::g_to_mps2(1.0));
  EXPECT_DOUBLE_EQ(unit_info(Unit::mg).si_factor, units::mg_to_mps2(1.0));
  EXPECT_DOUBLE_EQ(unit_info(Unit::ug).si_factor, units::ug_to_mps2(1.0));
  EXPECT_DOUBLE_EQ(unit_info(Unit::dps).si_factor, units::dps_to_radps(1.0));
  const UnitInfo c = unit_info(Unit::degC);
  EXPECT_DOUBLE_EQ(c.si_factor * 25.0 + c.si_offset, units::degC_to_K(25.0));
  EXPECT_EQ(unit_info(Unit::dps).label, "deg/s");
  EXPECT_EQ(unit_info(Unit::dps).si_label, "rad/s");
  EXPECT_EQ(unit_info(Unit::uT).quantity, Quantity::magnetic_field);
  EXPECT_DOUBLE_EQ(unit_info(Unit::gauss).si_factor, 1e-4);
  // Sensor outputs need a profile: not physical.
  EXPECT_FALSE(unit_info(Unit::counts).physical);
  EXPECT_FALSE(unit_info(Unit::V).physical);
  EXPECT_FALSE(unit_info(Unit::mV).physical);
  EXPECT_TRUE(unit_info(Unit::radps).physical);
}

TEST(UnitInfo, ChannelQuantityFromUnitThenName) {
  EXPECT_EQ(channel_quantity("acc_x_counts", Unit::counts), Quantity::acceleration);
  EXPECT_EQ(channel_quantity("gyro_z_V", Unit::V), Quantity::angular_rate);
  EXPECT_EQ(channel_quantity("temp_V", Unit::V), Quantity::temperature);
  EXPECT_EQ(channel_quantity("supply_V", Unit::V), Quantity::voltage);
  EXPECT_EQ(channel_quantity("x_counts", Unit::counts), Quantity::counts);
  EXPECT_EQ(channel_quantity("w_dps", Unit::dps), Quantity::angular_rate);
  EXPECT_EQ(channel_quantity("c0", Unit::unitless), Quantity::unknown);
  EXPECT_EQ(quantity_name(Quantity::angular_rate), "angular_rate");
}
