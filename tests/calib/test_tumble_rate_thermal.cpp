// Tumble formulas against the report's Tables 11-12, rate-table plateaus and sensitivity (synthetic and
// the report's Table 13 two-point test), thermal polynomial recovery and its guards.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memsnav/calib/rate_table.hpp"
#include "memsnav/calib/thermal.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav::calib;
using memsnav::units::deg_to_rad;

TEST(Tumble, ReportTables11And12) {
  // Table 11 (accelerometer 1): X reads inverted (-1g 3.49 V, +1g 1.5 V), Y -1g 1.46, +1g 3.44 V.
  const auto a1 = tumble_axes({1.5, 3.44}, {3.49, 1.46});
  EXPECT_NEAR(a1[0].scale_per_g, -0.995, 1e-12);  // V/g
  EXPECT_NEAR(a1[0].bias, 2.495, 1e-12);          // V
  EXPECT_NEAR(a1[1].scale_per_g, 0.99, 1e-12);
  EXPECT_NEAR(a1[1].bias, 2.45, 1e-12);
  // Table 12 (accelerometer 2) with its 0 g readings: X 1.48/2.48/3.48 -> SF 1.000 V/g, B 2.48 V, 0 g agrees.
  const TumbleAxis x2 = tumble_axis(3.48, 1.48, 2.48);
  EXPECT_NEAR(x2.scale_per_g, 1.0, 1e-12);
  EXPECT_NEAR(x2.bias, 2.48, 1e-12);
  EXPECT_NEAR(x2.zero_g_mismatch, 0.0, 1e-12);
  const TumbleAxis y2 = tumble_axis(3.45, 1.47, 2.51);
  EXPECT_NEAR(y2.scale_per_g, 0.99, 1e-12);
  EXPECT_NEAR(y2.bias, 2.46, 1e-12);
  EXPECT_NEAR(y2.zero_g_mismatch, 0.05, 1e-12);  // the 0 g reading sits 50 mV above the +-1 g midpoint
  EXPECT_THROW((void)tumble_axis(2.5, 2.5), memsnav::InputError);
}

TEST(Tumble, SixPositionRecoversCrossAxis) {
  Eigen::Matrix3d M;
  M << 1.01, 0.02, -0.01, 0.005, 0.98, 0.03, -0.02, 0.01, 1.02;  // V/g
  const Eigen::Vector3d b(2.5, 2.48, 2.52);
  std::vector<Eigen::Vector3d> f = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<Eigen::Vector3d> v;
  for (const auto& fi : f) v.push_back(M * fi + b);
  const auto r = six_position_fit(v, f);
  EXPECT_LT((r.M - M).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.bias - b).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(r.cross_axis(0, 1), 0.02 / 1.01, 1e-12);
  // Only +x, +y, +z and their sum: offset and scale inseparable along... still 4 positions spanning -> ok;
  // but all positions with z up only: degenerate.
  std::vector<Eigen::Vector3d> fz = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  EXPECT_THROW((void)six_position_fit(std::vector<Eigen::Vector3d>(4, b), fz), memsnav::InputError);
}

TEST(RateTable, ReportTable13TwoPoint) {
  // Zero-rate bias 2.603519 V, -2 deg/s gives 2.580146 V -> 11.687 mV/(deg/s).
  const auto r = fit_rate_table({0.0, deg_to_rad(-2.0)}, {2.603519, 2.580146});
  EXPECT_NEAR(r.sf_per_radps * deg_to_rad(1.0) * 1e3, 11.687, 1e-3);  // mV/(deg/s)
  EXPECT_NEAR(r.bias, 2.603519, 1e-9);
  EXPECT_TRUE(std::isnan(r.asymmetry_pct));  // one side only
  EXPECT_THROW((void)fit_rate_table({0.1, 0.1}, {2.6, 2.6}), memsnav::InputError);
}

TEST(RateTable, SyntheticPlateausSensitivityAsymmetryAndGSensitivity) {
  // Commanded rates (deg/s) held 8 s each with 2 s ramps; SF+ 12.6, SF- 12.4 mV/(deg/s), a cubic
  // nonlinearity, g-sensitivity 2 mV/(m/s^2) with the table tilting on some plateaus.
  const std::vector<double> rates_dps = {0, 10, 30, 60, 100, -10, -30, -60, -100, 0, 50, -50};
  const std::vector<double> tilt_f = {0, 0, 2, 0, 4, 1, 0, 3, 0, 5, 1, 2};  // m/s^2 along the table axis
  const double fs = 150.0, bias = 2.5;
  std::mt19937_64 eng(42);
  std::normal_distribution<double> nd(0.0, 1e-3);
  std::vector<double> t, y;
  double tt = 0.0, prev = 0.0;
  auto out_of = [&](double r, double f) {
    const double sf = r >= 0 ? 12.6e-3 : 12.4e-3;
    return bias + sf * r + 1e-3 * 12.5e-3 * fs * std::pow(r / fs, 3) + 2e-3 * f;
  };
  for (std::size_t p = 0; p < rates_dps.size(); ++p) {
    for (int k = 0; k < 200; ++k, tt += 0.01) {  // ramp
      const double r = prev + (rates_dps[p] - prev) * k / 200.0;
      t.push_back(tt);
      y.push_back(out_of(r, 0.0) + 5.0 * nd(eng));
    }
    for (int k = 0; k < 800; ++k, tt += 0.01) {
      t.push_back(tt);
      y.push_back(out_of(rates_dps[p], tilt_f[p]) + nd(eng));
    }
    prev = rates_dps[p];
  }
  PlateauOptions po;
  auto plateaus = detect_rate_plateaus(t, y, po);
  ASSERT_EQ(plateaus.size(), rates_dps.size());
  std::vector<double> rates;
  for (double r : rates_dps) rates.push_back(deg_to_rad(r));
  // Wrong count -> clear error listing plateaus.
  EXPECT_THROW(assign_rates(plateaus, std::vector<double>(rates.begin(), rates.end() - 1)), memsnav::InputError);
  assign_rates(plateaus, rates);
  std::vector<double> means, fsv;
  for (std::size_t i = 0; i < plateaus.size(); ++i) {
    means.push_back(plateaus[i].mean);
    fsv.push_back(tilt_f[i]);
  }
  const auto r = fit_rate_table(rates, means, fsv, deg_to_rad(fs));
  const double sf_mV_dps = r.sf_per_radps * deg_to_rad(1.0) * 1e3;
  EXPECT_NEAR(sf_mV_dps, 12.5, 0.05);
  EXPECT_NEAR(r.sf_pos_per_radps * deg_to_rad(1.0) * 1e3, 12.6, 0.03);
  EXPECT_NEAR(r.sf_neg_per_radps * deg_to_rad(1.0) * 1e3, 12.4, 0.03);
  EXPECT_NEAR(r.asymmetry_pct, 1.6, 0.3);
  EXPECT_NEAR(r.g_sensitivity_per_mps2, 2e-3, 2e-4);
  EXPECT_GT(r.max_nonlinearity_pct_fs, 0.01);
  EXPECT_LT(r.max_nonlinearity_pct_fs, 2.0);
  // Nominal-SF assignment recovers the same rates (step 10 deg/s).
  auto p2 = plateaus;
  assign_rates_nominal(p2, 12.5e-3 / deg_to_rad(1.0), deg_to_rad(10.0), 2.5);
  for (std::size_t i = 0; i < p2.size(); ++i) EXPECT_NEAR(p2[i].rate_radps, rates[i], 1e-9) << i;
}

TEST(Thermal, RecoversKnownPolynomialAndCompensates) {
  // Gyro bias b(T) = 2.5 + 2e-3 (T-298) - 4e-5 (T-298)^2 V, SF s(T) = 0.716 (1 - 1e-3 (T-298)) V/(rad/s);
  // temperature from the TEMP pin (2.50 V at 298 K, 8.4 mV/K).
  memsnav::sensor::TemperatureSensor ts;
  std::mt19937_64 eng(7);
  std::normal_distribution<double> nd(0.0, 5e-4);
  std::vector<double> T, u, y;
  for (int i = 0; i < 4000; ++i) {
    const double Ttrue = 273.0 + 50.0 * i / 3999.0;
    const double Vtemp = ts.V_at_ref + ts.scale_V_per_K * (Ttrue - ts.T_ref_K);
    const double Tk = temperature_from_volts(ts, Vtemp);
    const double rate = (i % 4 == 0) ? 0.0 : deg_to_rad((i % 4) * 20.0 - 40.0);
    const double dT = Tk - 298.0;
    T.push_back(Tk);
    u.push_back(rate);
    y.push_back(2.5 + 2e-3 * dT - 4e-5 * dT * dT + 0.716 * (1 - 1e-3 * dT) * rate + nd(eng));
  }
  EXPECT_NEAR(temperature_from_volts(ts, 2.50 + 0.084), 308.0, 1e-9);
  ThermalOptions o;
  o.bias_order = 2;
  o.sf_order = 1;
  const ThermalFit f = fit_thermal(T, u, y, o);
  for (double Tk : {275.0, 298.0, 320.0}) {
    const double dT = Tk - 298.0;
    EXPECT_NEAR(f.bias_at(Tk), 2.5 + 2e-3 * dT - 4e-5 * dT * dT, 1e-4) << Tk;
    EXPECT_NEAR(f.sf_at(Tk), 0.716 * (1 - 1e-3 * dT), 1e-4) << Tk;
  }
  EXPECT_LT(f.rms_after, 6e-4);
  EXPECT_GT(f.rms_before, 10.0 * f.rms_after);
  const double dT = 10.0;
  const double yy = 2.5 + 2e-3 * dT - 4e-5 * dT * dT + 0.716 * (1 - 1e-3 * dT) * 0.3;
  EXPECT_NEAR(f.compensate(yy, 308.0), 0.3, 1e-3);
}

TEST(Thermal, NarrowSpanIsAClearError) {
  std::vector<double> T(1000), u(1000, 0.0), y(1000, 2.5);
  for (std::size_t i = 0; i < T.size(); ++i) T[i] = 298.0 + 0.4 * static_cast<double>(i) / 999.0;
  try {
    (void)fit_thermal(T, u, y, {});
    FAIL();
  } catch (const memsnav::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("temperature span"), std::string::npos) << e.what();
  }
  // Two temperatures only cannot carry a quadratic.
  for (std::size_t i = 0; i < T.size(); ++i) T[i] = i % 2 ? 290.0 : 310.0;
  EXPECT_THROW((void)fit_thermal(T, u, y, {}), memsnav::InputError);
  y[3] = std::nan("");
  EXPECT_THROW((void)fit_thermal(T, u, y, {}), memsnav::InputError);
}
