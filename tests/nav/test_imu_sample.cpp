// The conversion stage (nav::ImuConverter): counts / volts / physical units -> the SI sample, with the
// report's formulas (5.2.3-5.2.4), the calibration in force, clipped flags, temperature, missing axes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/imu_sample.hpp"

using namespace memsnav;

namespace {

Layout layout(std::initializer_list<std::pair<const char*, Unit>> ch) {
  Layout l;
  for (const auto& [n, u] : ch) l.channels.push_back({n, u});
  return l;
}

Layout counts_layout() {
  return layout({{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}});
}

}  // namespace

TEST(ImuConverter, CountsToSiWithTheReportsFormulas) {
  // Report 5.2.3-5.2.4: v = c * 5/1023, u = v - bias, a = u / (1 V/g) * 9.80665, r = u / 12.5 mV/(deg/s).
  nav::ImuConverter conv(counts_layout(), nav::front_end(legacy::Params{}), "t");
  const double vpc = 5.0 / 1023.0;
  nav::ImuCalibration cal;
  cal.acc_zero_V = Eigen::Vector3d(512 * vpc, 510 * vpc, 0.0);
  cal.gyro_zero_V = Eigen::Vector3d(0.0, 0.0, 508 * vpc);
  conv.set_calibration(cal);
  Frame f;
  f.t_ns = 165'000'000;
  f.value[0] = 522;
  f.value[1] = 500;
  f.value[2] = 533;
  f.saturated = 1U << 2;
  const nav::ImuSample s = conv.convert(f);
  EXPECT_EQ(s.t_ns, 165'000'000);
  EXPECT_EQ(s.present, nav::kPlanarAxes);
  EXPECT_TRUE(s.has(nav::kAccX | nav::kGyroZ));
  EXPECT_FALSE(s.has(nav::kAccZ));
  EXPECT_NEAR(s.f_ib_b.x(), 10 * vpc * 9.80665, 1e-12);
  EXPECT_NEAR(s.f_ib_b.y(), -10 * vpc * 9.80665, 1e-12);
  EXPECT_EQ(s.f_ib_b.z(), 0.0);  // absent
  EXPECT_NEAR(s.w_ib_b.z(), 25 * vpc / 0.0125 * std::numbers::pi / 180.0, 1e-12);  // clockwise positive
  EXPECT_EQ(s.acc_counts.x(), 522.0);
  EXPECT_EQ(s.gyro_counts.z(), 533.0);
  EXPECT_TRUE(std::isnan(s.acc_counts.z()));
  EXPECT_TRUE(s.gyro_clipped[2]);
  EXPECT_FALSE(s.acc_clipped[0]);
  EXPECT_FALSE(s.temperature_K.has_value());
  // Same arithmetic as the legacy pipeline's step 3/4 (bit for bit).
  legacy::Integrator in(legacy::Params{}, nav::legacy_bias(cal));
  const auto sv = in.convert(522, 500, 533);
  EXPECT_EQ(s.f_ib_b.x(), sv.acc_x_mps2);
  EXPECT_EQ(s.f_ib_b.y(), sv.acc_y_mps2);
  EXPECT_EQ(s.w_ib_b.z(), sv.rate_dps * std::numbers::pi / 180.0);
}

TEST(ImuConverter, VoltsAndMillivoltsGiveTheCounts) {
  const auto l = layout({{"acc_x_V", Unit::V}, {"acc_y_mV", Unit::mV}, {"gyro_z_counts", Unit::counts}});
  nav::ImuConverter conv(l, nav::front_end(legacy::Params{}), "t");
  EXPECT_EQ(conv.analog(), nav::kPlanarAxes);
  Frame f;
  f.value[0] = 2.5;
  f.value[1] = 2500.0;
  f.value[2] = 512;
  const auto s = conv.convert(f);
  EXPECT_NEAR(s.acc_counts.x(), 2.5 / (5.0 / 1023.0), 1e-9);
  EXPECT_NEAR(s.acc_counts.y(), 2.5 / (5.0 / 1023.0), 1e-9);
  EXPECT_NEAR(s.f_ib_b.x(), 2.5 * 9.80665, 1e-12);  // zero calibration: u = v
}

TEST(ImuConverter, PhysicalUnitsThroughTheUnitTableWithSiBias) {
  const auto l = layout({{"acc_x_g", Unit::g}, {"acc_y_mps2", Unit::mps2}, {"acc_z_g", Unit::g},
                         {"gyro_z_dps", Unit::dps}, {"gyro_x_radps", Unit::radps}, {"temp_degC", Unit::degC}});
  nav::ImuConverter conv(l, nav::front_end(legacy::Params{}), "t");
  EXPECT_EQ(conv.present(), nav::kAccX | nav::kAccY | nav::kAccZ | nav::kGyroZ | nav::kGyroX);
  EXPECT_EQ(conv.analog(), 0);
  nav::ImuCalibration cal;
  cal.gyro_bias_radps = Eigen::Vector3d(0.0, 0.0, 0.01);
  cal.acc_bias_mps2 = Eigen::Vector3d(0.1, 0.0, 0.0);
  conv.set_calibration(cal);
  Frame f;
  f.value = {0.5, 1.25, -1.0, 90.0, 0.2, 25.0};
  const auto s = conv.convert(f);
  EXPECT_NEAR(s.f_ib_b.x(), 0.5 * 9.80665 - 0.1, 1e-12);
  EXPECT_NEAR(s.f_ib_b.y(), 1.25, 1e-15);
  EXPECT_NEAR(s.f_ib_b.z(), -9.80665, 1e-12);  // level at rest reads -g on z down
  EXPECT_NEAR(s.w_ib_b.z(), std::numbers::pi / 2.0 - 0.01, 1e-12);
  EXPECT_NEAR(s.w_ib_b.x(), 0.2, 1e-15);
  ASSERT_TRUE(s.temperature_K.has_value());
  EXPECT_NEAR(*s.temperature_K, 298.15, 1e-12);
  EXPECT_TRUE(std::isnan(s.acc_counts.x()));
  // The run and the legacy navigator need counts: refused, naming the channel.
  try {
    conv.require(nav::kPlanarAxes, true);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t");
    EXPECT_EQ(e.field(), "acc_x_counts");
    EXPECT_NE(std::string(e.what()).find("acc_x_g"), std::string::npos);
  }
  EXPECT_NO_THROW(conv.require(nav::kPlanarAxes, false));
  EXPECT_THROW(conv.require(nav::kGyroY, false), InputError);
}

TEST(ImuConverter, PrefersCountsAndValidatesTheFrontEnd) {
  const auto l = layout({{"acc_x_V", Unit::V}, {"acc_x_counts", Unit::counts}});
  nav::ImuConverter conv(l, nav::front_end(legacy::Params{}), "t");
  EXPECT_EQ(conv.channel(0), 1U);
  nav::FrontEnd bad;
  bad.adc_bits = 0;
  EXPECT_THROW(nav::ImuConverter(l, bad, "t"), std::invalid_argument);
}

TEST(FrontEnd, FromTheTestBedProfileMatchesThePipelineConstants) {
  const auto tb = io::load_testbed("testbed-2007");
  const nav::FrontEnd fe = nav::front_end(tb);
  const legacy::Params p = legacy::params_from_testbed(tb);
  EXPECT_EQ(fe.adc_bits, p.adc_bits);
  EXPECT_EQ(fe.volts_per_count(), p.volts_per_count());
  EXPECT_EQ(fe.acc_sf_V_per_g.x(), p.acc_x_sf_V_per_g);
  EXPECT_EQ(fe.gyro_sf_V_per_dps.z(), p.gyro_sf_V_per_dps);
  const legacy::Bias b{2.5, 2.49, 2.51};
  const legacy::Bias back = nav::legacy_bias(nav::calibration_from(b));
  EXPECT_EQ(back.acc_x_V, b.acc_x_V);
  EXPECT_EQ(back.acc_y_V, b.acc_y_V);
  EXPECT_EQ(back.gyro_V, b.gyro_V);
}

TEST(UnitHelpers, VoltsAndSiOfOneValue) {
  const nav::FrontEnd fe = nav::front_end(legacy::Params{});
  EXPECT_EQ(nav::to_volts(Unit::counts, 1023.0, fe), 5.0);
  EXPECT_EQ(nav::to_volts(Unit::V, 2.5, fe), 2.5);
  EXPECT_NEAR(nav::to_volts(Unit::mV, 2500.0, fe), 2.5, 1e-15);
  EXPECT_THROW(nav::to_volts(Unit::g, 1.0, fe), std::invalid_argument);
  EXPECT_NEAR(*nav::to_si(Unit::g, 1.0), 9.80665, 1e-15);
  EXPECT_NEAR(*nav::to_si(Unit::dps, 180.0), std::numbers::pi, 1e-15);
  EXPECT_EQ(*nav::to_si(Unit::radps, 0.5), 0.5);
  EXPECT_FALSE(nav::to_si(Unit::counts, 1.0).has_value());
}
