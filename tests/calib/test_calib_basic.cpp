// The report's calibration arithmetic with the report's own numbers (5.2.1, 6.2, 6.7.4, 6.7.5).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "memsnav/calib/basic.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sensor/adc.hpp"

using namespace memsnav;

namespace {
Layout testbed_layout() {
  Layout l;
  l.channels = {{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}};
  return l;
}
}  // namespace

TEST(CalibBasic, GyroSensitivityTable13) {
  // Table 13: zero 2.603519 V, -2 deg/s gives 2.580146 V -> 11.687 mV/deg/s.
  const double S = calib::gyro_sensitivity_V_per_radps(2.603519, 2.580146, units::dps_to_radps(-2.0));
  const double S_mV_per_dps = S * 1e3 * units::kPi / 180.0;
  // (2.580146 - 2.603519) / -2 = 11.6865 mV/deg/s exactly; the report prints a difference of .023374 V
  // (one digit off the voltages it lists) and hence 11.687.
  EXPECT_NEAR(S_mV_per_dps, 11.6865, 1e-9);
  EXPECT_NEAR(S_mV_per_dps, 11.687, 0.00051);
  // Within the ADXRS150 datasheet limits (11.25..13.75 mV/deg/s).
  EXPECT_TRUE(io::load_profile("adxrs150").sensitivity_V_per_si.within(S));
  EXPECT_THROW(calib::gyro_sensitivity_V_per_radps(2.6, 2.58, 0.0), std::invalid_argument);
}

TEST(CalibBasic, NullResistor) {
  // 6.7.4: V_NULL0 = 2.57 V to 2.5 V: 2.5 * 180 kOhm / 0.07 V = 6.43 MOhm (the report rounds to 6.1 MOhm).
  const auto r = calib::null_adjust_resistor(2.57, 2.5);
  EXPECT_NEAR(r.R_ohm, 2.5 * 180e3 / 0.07, 1.0);
  EXPECT_GT(r.R_ohm, 6.1e6);
  EXPECT_LT(r.R_ohm, 6.5e6);
  EXPECT_TRUE(r.to_supply);  // null must decrease -> resistor to the supply
  const auto up = calib::null_adjust_resistor(2.45, 2.5);
  EXPECT_FALSE(up.to_supply);
  EXPECT_NEAR(up.R_ohm, 9e6, 1.0);
  EXPECT_THROW(calib::null_adjust_resistor(2.5, 2.5), std::invalid_argument);
}

TEST(CalibBasic, Capacitors) {
  const auto gyro = io::load_profile("adxrs150");
  const auto acc = io::load_profile("adxl203");
  EXPECT_NEAR(calib::capacitor_for_bandwidth_F(gyro, 1.0) * 1e6, 0.884, 0.001);  // the report's 0.88 uF
  EXPECT_NEAR(calib::capacitor_for_bandwidth_F(acc, 1.0) * 1e6, 4.974, 0.001);   // the report fitted 4.7 uF
  EXPECT_NEAR(acc.bandwidth_hz(4.7e-6), 1.058, 0.001);
}

TEST(CalibBasic, NyquistReportFinding) {
  const auto initial = calib::nyquist_check(io::load_testbed("testbed-2007-initial"));
  ASSERT_EQ(initial.size(), 2U);
  for (const auto& c : initial) {
    EXPECT_FALSE(c.ok) << c.message;
    EXPECT_NEAR(c.sample_rate_hz, 1 / 0.165, 1e-9);
    EXPECT_NE(c.message.find("WARNING"), std::string::npos);
  }
  EXPECT_NEAR(initial[0].bandwidth_hz, 49.74, 0.01);
  EXPECT_NEAR(initial[1].bandwidth_hz, 40.19, 0.01);
  const auto fin = calib::nyquist_check(io::load_testbed("testbed-2007"));
  for (const auto& c : fin) {
    EXPECT_TRUE(c.ok) << c.message;
    EXPECT_TRUE(c.ok_worst_case) << c.message;
    // A one-pole filter at 1 Hz still passes about a fifth of the noise power above fs/2 = 3.03 Hz.
    EXPECT_GT(c.aliased_noise_fraction, 0.15);
    EXPECT_LT(c.aliased_noise_fraction, 0.25);
  }
  // At 2 Hz sampling the 1 Hz filter sits exactly at Nyquist (passes); at 1.9 Hz it fails.
  const auto gyro = io::load_profile("adxrs150");
  const double C = calib::capacitor_for_bandwidth_F(gyro, 1.0);
  EXPECT_TRUE(calib::nyquist_check(gyro, C, 2.0).ok);
  EXPECT_FALSE(calib::nyquist_check(gyro, C, 1.9).ok);
  EXPECT_THROW(calib::nyquist_check(gyro, C, 0.0), std::invalid_argument);
}

TEST(CalibBasic, TumbleReportTables) {
  // Table 12, accelerometer 2 X: -1 g 1.48 V, +1 g 3.48 V -> SF 1.00 V/g, B 2.48 V.
  const auto r = calib::tumble_axis(3.48, 1.48);
  EXPECT_NEAR(r.scale_per_g, 1.00, 1e-12);
  EXPECT_NEAR(r.bias, 2.48, 1e-12);
  // Table 11, accelerometer 1 X is mounted reversed: +1 g reads 1.5 V -> negative SF.
  const auto rev = calib::tumble_axis(1.5, 3.49);
  EXPECT_NEAR(rev.scale_per_g, -0.995, 1e-12);
  EXPECT_NEAR(rev.bias, 2.495, 1e-12);
  EXPECT_THROW(calib::tumble_axis(2.5, 2.5), InputError);
}

TEST(CalibBasic, ReportBiasGyroFirstThenAccelerometers) {
  const Layout l = testbed_layout();
  // Frames 0..49: gyro 530, acc 510/520; frames 50..99: gyro 540, acc 511/521 (distinct so windows show).
  std::vector<Frame> fr(120);
  for (std::size_t i = 0; i < fr.size(); ++i) {
    fr[i].t_ns = static_cast<std::int64_t>(i) * 165'000'000;
    const bool second = i >= 50;
    fr[i].value[0] = second ? 511 : 510;
    fr[i].value[1] = second ? 521 : 520;
    fr[i].value[2] = second ? 540 : 530;
  }
  fr[60].saturated = 1U;  // acc_x flagged in the accel window
  const auto b = calib::report_bias(fr, l, 50);
  EXPECT_EQ(b.gyro.used.begin, 0U);
  EXPECT_EQ(b.gyro.used.end, 50U);
  EXPECT_EQ(b.acc_x.used.begin, 50U);
  EXPECT_EQ(b.acc_x.used.end, 100U);
  EXPECT_DOUBLE_EQ(b.gyro.mean, 530);
  EXPECT_DOUBLE_EQ(b.acc_x.mean, 511);
  EXPECT_DOUBLE_EQ(b.acc_y.mean, 521);
  EXPECT_DOUBLE_EQ(b.acc_x.mean_V, sensor::counts_to_volts({}, 511));
  EXPECT_EQ(b.acc_x.saturated, 1U);
  EXPECT_EQ(b.acc_y.saturated, 0U);
  EXPECT_DOUBLE_EQ(b.gyro.stddev, 0.0);
  const auto same = calib::report_bias(fr, l, 50, false);
  EXPECT_DOUBLE_EQ(same.acc_x.mean, 510);
  EXPECT_EQ(same.acc_x.used.begin, 0U);
  // Mixed window: mean and sample std are exact.
  const auto mixed = calib::average_channel(fr, l, "gyro_z_counts", {40, 60});
  EXPECT_DOUBLE_EQ(mixed.mean, 535);
  EXPECT_NEAR(mixed.stddev, std::sqrt(20 * 25.0 / 19.0), 1e-12);
  EXPECT_THROW(calib::report_bias(std::span<const Frame>(fr.data(), 99), l, 50), std::invalid_argument);
  EXPECT_NO_THROW(calib::report_bias(std::span<const Frame>(fr.data(), 50), l, 50, false));
  EXPECT_THROW(calib::report_bias(fr, l, 0), std::invalid_argument);
  EXPECT_THROW(calib::average_channel(fr, l, "acc_z_counts", {0, 5}), std::invalid_argument);
}
