// ADC (the report's x 5/1023), checked conversion, transfer functions, ratiometric correction, the
// temperature sensor and the RC filter.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "memsnav/core/units.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sensor/adc.hpp"
#include "memsnav/sensor/analog.hpp"

using namespace memsnav;
using namespace memsnav::sensor;

TEST(Adc, CountsToVoltsIsExactlyFiveOver1023) {
  const AdcConfig adc;  // 10 bit, 5 V
  EXPECT_EQ(adc.max_count(), 1023);
  for (int c = 0; c <= 1023; ++c) EXPECT_EQ(counts_to_volts(adc, c), c * 5.0 / 1023.0) << c;
  EXPECT_EQ(counts_to_volts(adc, 1023), 5.0);
  EXPECT_EQ(counts_to_volts(adc, 0), 0.0);
  // The report's constant 0.0048876 V/count (5.2.3), to its 7 digits.
  EXPECT_NEAR(counts_to_volts(adc, 1), 0.0048876, 5e-8);
  const AdcConfig a12{12, 3.3};
  EXPECT_EQ(counts_to_volts(a12, 4095), 3.3);
  EXPECT_EQ(counts_to_volts(a12, 100), 100 * 3.3 / 4095.0);
}

TEST(Adc, VoltsToCountsRoundsAndClips) {
  const AdcConfig adc;
  EXPECT_EQ(volts_to_counts(adc, 2.5).counts, 512);  // 2.5/5*1023 = 511.5 -> nearest even (nearbyint)
  EXPECT_EQ(volts_to_counts(adc, 2.503).counts, 512);
  EXPECT_FALSE(volts_to_counts(adc, 2.5).clipped);
  for (int c = 0; c <= 1023; ++c) EXPECT_EQ(volts_to_counts(adc, counts_to_volts(adc, c)).counts, c);  // round trip
  EXPECT_EQ(volts_to_counts(adc, -0.3).counts, 0);
  EXPECT_TRUE(volts_to_counts(adc, -0.3).clipped);
  EXPECT_EQ(volts_to_counts(adc, 5.4).counts, 1023);
  EXPECT_TRUE(volts_to_counts(adc, 5.4).clipped);
  EXPECT_FALSE(volts_to_counts(adc, 5.0).clipped);
  EXPECT_THROW(volts_to_counts(adc, std::nan("")), std::invalid_argument);
  EXPECT_THROW(volts_to_counts(AdcConfig{0, 5.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(volts_to_counts(AdcConfig{10, -5.0}, 1.0), std::invalid_argument);
}

TEST(Adc, CheckedConversionRejectsAndFlags) {
  const AdcConfig adc;
  EXPECT_EQ(check_counts(adc, 1024).status, CountStatus::above_full_scale);
  EXPECT_EQ(check_counts(adc, -1).status, CountStatus::negative);
  EXPECT_EQ(check_counts(adc, 511.5).status, CountStatus::not_integer);
  EXPECT_EQ(check_counts(adc, std::numeric_limits<double>::infinity()).status, CountStatus::not_finite);
  EXPECT_EQ(check_counts(adc, std::nan("")).status, CountStatus::not_finite);
  const auto ok = check_counts(adc, 512);
  EXPECT_EQ(ok.status, CountStatus::ok);
  EXPECT_EQ(ok.volts, 512 * 5.0 / 1023.0);
  EXPECT_FALSE(ok.saturated());
  EXPECT_TRUE(check_counts(adc, 0).at_adc_limit);
  EXPECT_TRUE(check_counts(adc, 1023).at_adc_limit);
  EXPECT_FALSE(check_counts(adc, 1022).at_adc_limit);
  EXPECT_STRNE(describe(CountStatus::above_full_scale), "ok");
  // Sensor swing: ADXL203 can only reach 0.2..4.5 V (guaranteed), ADXRS150 0.25..Vs-0.25.
  const auto acc = io::load_profile("adxl203");
  EXPECT_TRUE(check_counts(adc, 30, &acc).beyond_swing);    // 0.147 V
  EXPECT_FALSE(check_counts(adc, 50, &acc).beyond_swing);   // 0.244 V
  EXPECT_TRUE(check_counts(adc, 930, &acc).beyond_swing);   // 4.545 V
  EXPECT_FALSE(check_counts(adc, 900, &acc).beyond_swing);  // 4.399 V
  EXPECT_TRUE(check_counts(adc, 930, &acc).saturated());
  const auto gyro = io::load_profile("adxrs150");
  EXPECT_TRUE(check_counts(adc, 975, &gyro).beyond_swing);          // 4.765 V >= 4.75 V
  EXPECT_FALSE(check_counts(adc, 975, &gyro, 5.25).beyond_swing);   // swing high is 5.0 V at Vs = 5.25 V
  EXPECT_TRUE(check_counts(adc, 50, &gyro).beyond_swing);           // 0.244 V <= 0.25 V
}

TEST(Analog, ReportTransferFunctions) {
  // A = (Vo - B)/SF: 3.5 V at B = 2.5 V, SF = 1 V/g -> 1 g.
  EXPECT_NEAR(accel_volts_to_mps2(3.5, 2.5, 1.0), units::kStandardGravity, 1e-12);
  EXPECT_NEAR(accel_volts_to_mps2(2.0, 2.5, 1.0), -0.5 * units::kStandardGravity, 1e-12);
  // Gyro: 2.5125 V at a 2.5 V null, 12.5 mV/deg/s -> 1 deg/s clockwise.
  EXPECT_NEAR(gyro_volts_to_radps(2.5125, 2.5, 0.0125), units::deg_to_rad(1.0), 1e-12);
  EXPECT_THROW(accel_volts_to_mps2(1, 1, 0), std::invalid_argument);
  const auto gyro = io::load_profile("adxrs150");
  const Transfer t = nominal_transfer(gyro);
  EXPECT_DOUBLE_EQ(t.zero_V, 2.5);
  EXPECT_NEAR(volts_to_si(t, si_to_volts(t, 0.7)), 0.7, 1e-12);
  EXPECT_NEAR(si_to_volts(t, units::deg_to_rad(100.0)), 2.5 + 1.25, 1e-12);
}

TEST(Analog, RatiometricAccelerometerScalesWithSupply) {
  const auto acc = io::load_profile("adxl203");
  const Transfer t5 = transfer_at_supply(acc, 5.0);
  EXPECT_DOUBLE_EQ(t5.zero_V, 2.5);
  const Transfer t = transfer_at_supply(acc, 4.8);
  EXPECT_NEAR(t.zero_V, 2.4, 1e-12);  // 0 g = Vs/2
  EXPECT_NEAR(t.sensitivity_V_per_si * units::kStandardGravity, 0.96, 1e-12);
  // A 1 g reading taken at Vs = 4.8 V and converted with the 5 V figures is wrong by 4 %, corrected is exact.
  const double Vo = si_to_volts(t, units::kStandardGravity);
  EXPECT_NEAR(volts_to_si(t, Vo), units::kStandardGravity, 1e-12);
  EXPECT_GT(std::fabs(volts_to_si(t5, Vo) - units::kStandardGravity), 0.1);
  // Calibrated values move with the supply the same way.
  const Transfer cal{2.512, 1.01 / units::kStandardGravity};
  const Transfer moved = correct_for_supply(acc, cal, 5.0, 5.2);
  EXPECT_NEAR(moved.zero_V, 2.512 * 1.04, 1e-12);
  EXPECT_THROW(correct_for_supply(acc, cal, 5.0, 0.0), std::invalid_argument);
}

TEST(Analog, GyroNullNotRatiometric) {
  const auto g = io::load_profile("adxrs150");
  const Transfer t = transfer_at_supply(g, 5.25);
  const Transfer t5 = nominal_transfer(g);
  // Null moves by 1 deg/s/V * 0.25 V = 0.25 deg/s = 3.125 mV, not by 5 % (125 mV) as a ratiometric part would.
  EXPECT_NEAR(t.zero_V - t5.zero_V, 0.25 * 0.0125, 1e-12);
  // Sensitivity changes by 0.7 %/V * 0.25 V.
  EXPECT_NEAR(t.sensitivity_V_per_si / t5.sensitivity_V_per_si, 1.0 + 0.007 * 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(transfer_at_supply(g, 5.0).zero_V, 2.5);
}

TEST(Analog, TemperatureSensor) {
  const auto g = io::load_profile("adxrs150");
  const auto& ts = *g.temperature_sensor;
  EXPECT_DOUBLE_EQ(temperature_volts_to_K(ts, 2.50), 298.0);
  EXPECT_NEAR(temperature_volts_to_K(ts, 2.50 + 0.084), 308.0, 1e-9);
  EXPECT_NEAR(temperature_K_to_volts(ts, 273.15 + 85), 2.50 + 0.0084 * (358.15 - 298), 1e-12);
  EXPECT_NEAR(temperature_volts_to_K(ts, temperature_K_to_volts(ts, 250.0)), 250.0, 1e-9);
}

TEST(Analog, RcFilter) {
  EXPECT_NEAR(rc_bandwidth_hz(32e3, 0.1e-6), 49.74, 0.01);  // eval board "50 Hz"
  EXPECT_NEAR(rc_capacitor_F(180e3, 1.0), 0.8842e-6, 0.0001e-6);
  EXPECT_NEAR(rc_gain(1.0, 1.0), 1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(rc_noise_fraction_above(1.0, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(rc_noise_fraction_above(1.0, 1.0), 0.5, 1e-12);
  EXPECT_THROW(rc_bandwidth_hz(-1, 1), std::invalid_argument);
  EXPECT_THROW(rc_capacitor_F(1, 0), std::invalid_argument);
}
