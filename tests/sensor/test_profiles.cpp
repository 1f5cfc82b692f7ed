// Bundled profiles load and equal the datasheet tables (report Appendices A and B) in SI; every loader
// error names file, line and key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <unistd.h>

#include "memsnav/core/error.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "scratch.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
constexpr double kG = 9.80665;
constexpr double kDeg = std::numbers::pi / 180.0;

// Relative comparison for converted figures.
void near_rel(double got, double want, double rel = 1e-12) { EXPECT_NEAR(got, want, std::fabs(want) * rel) << want; }

fs::path tmp_dir() {
  static const memsnav::test::ScratchDir d("profiles");
  return d.path();
}


// Parse `text`, expect an InputError whose field contains `field` and whose line is `line` (0 = any).
void expect_error(const std::string& text, const std::string& field, std::size_t line = 0,
                  const std::string& what_part = "") {
  try {
    (void)io::parse_profile(text, "bad.yaml");
    ADD_FAILURE() << "no error for field " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_NE(e.field().find(field), std::string::npos) << "field '" << e.field() << "' want " << field << ": " << e.what();
    if (line) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
    if (!what_part.empty()) {
      EXPECT_NE(std::string(e.what()).find(what_part), std::string::npos) << e.what();
    }
  }
}

const std::string kMinimal =
    "type: accelerometer\nname: X\ndatasheet: d\naxes: [x]\nrange_g: 2\nsensitivity_mV_per_g: 1000\n"
    "zero_V: 2.5\nfilter_R_kohm: 32\n";
}  // namespace

TEST(Profiles, ListHasAllBundled) {
  const auto names = io::list_profiles();
  for (const char* n : {"adxl203", "adxrs150", "adxrs300", "testbed-2007", "testbed-2007-initial"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(Profiles, EveryBundledProfileLoads) {
  for (const auto& n : io::list_profiles()) {
    SCOPED_TRACE(n);
    if (io::profile_type(n) == "testbed") {
      const auto tb = io::load_testbed(n);
      EXPECT_FALSE(tb.name.empty());
    } else {
      const auto p = io::load_profile(n);
      EXPECT_FALSE(p.datasheet.empty());
      EXPECT_GT(p.sensitivity_V_per_si.nominal(), 0.0);
    }
  }
}

TEST(Profiles, Adxl203MatchesAppendixB) {
  const auto p = io::load_profile("adxl203");
  EXPECT_EQ(p.name, "ADXL203");
  EXPECT_EQ(p.kind, sensor::SensorKind::accelerometer);
  EXPECT_EQ(p.axes, (std::vector<std::string>{"x", "y"}));
  EXPECT_TRUE(p.ratiometric);
  near_rel(p.range_si, 1.7 * kG);
  near_rel(p.sensitivity_V_per_si.min, 0.960 / kG);
  near_rel(p.sensitivity_V_per_si.typ, 1.000 / kG);
  near_rel(p.sensitivity_V_per_si.max, 1.040 / kG);
  near_rel(p.sensitivity_per_supply_V_per_V_per_si.min, 0.186 / kG);
  near_rel(p.sensitivity_per_supply_V_per_V_per_si.max, 0.215 / kG);
  EXPECT_DOUBLE_EQ(p.zero_V.min, 2.4);
  EXPECT_DOUBLE_EQ(p.zero_V.typ, 2.5);
  EXPECT_DOUBLE_EQ(p.zero_V.max, 2.6);
  near_rel(p.zero_deviation_si.typ, 25e-3 * kG);
  // +-0.8 mg/degC max through 1 V/g -> +-0.8 mV/K; typical 0.1 mV/K.
  near_rel(p.zero_tempco_V_per_K.max, 0.8e-3);
  near_rel(p.zero_tempco_V_per_K.min, -0.8e-3);
  near_rel(p.zero_tempco_V_per_K.typ, 0.1e-3);
  near_rel(p.sensitivity_tempco_frac.typ, 0.003);
  near_rel(p.nonlinearity_frac_fs.typ, 0.002);
  near_rel(p.nonlinearity_frac_fs.max, 0.0125);
  near_rel(p.cross_axis_frac.typ, 0.015);
  near_rel(p.cross_axis_frac.max, 0.03);
  near_rel(p.alignment_error_rad, 1.0 * kDeg);
  near_rel(p.axis_to_axis_alignment_rad, 0.1 * kDeg);
  near_rel(p.noise_density_si_per_sqrt_hz, 110e-6 * kG);
  near_rel(p.output_noise_V_rms.typ, 1e-3);
  near_rel(p.output_noise_V_rms.max, 3e-3);
  near_rel(p.filter_R_ohm.min, 24e3);
  near_rel(p.filter_R_ohm.typ, 32e3);
  near_rel(p.filter_R_ohm.max, 40e3);
  near_rel(p.filter_C_F_range.min, 0.002e-6);
  near_rel(p.filter_C_F_range.max, 10e-6);
  near_rel(p.default_C_F, 0.1e-6);
  near_rel(p.resonant_frequency_hz, 5500);
  ASSERT_EQ(p.self_tests.size(), 1U);
  EXPECT_EQ(p.self_tests[0].pin, "ST");
  near_rel(p.self_tests[0].response_V.min, 0.450);
  near_rel(p.self_tests[0].response_V.typ, 0.750);
  near_rel(p.self_tests[0].response_V.max, 1.100);
  EXPECT_DOUBLE_EQ(p.swing_low_V, 0.2);   // guaranteed low swing
  EXPECT_DOUBLE_EQ(p.swing_high_V, 4.5);  // guaranteed high swing
  EXPECT_DOUBLE_EQ(p.supply_V.min, 3.0);
  EXPECT_DOUBLE_EQ(p.supply_V.max, 6.0);
  near_rel(p.supply_current_A.max, 1.1e-3);
  near_rel(p.turn_on_time_s, 0.020);
  near_rel(p.temp_min_K, 233.15);
  near_rel(p.temp_max_K, 398.15);
  EXPECT_FALSE(p.temperature_sensor.has_value());
  EXPECT_TRUE(std::isnan(p.g_sensitivity_si_per_mps2));
  // Datasheet footnote 6: 0.002 uF -> 2500 Hz, 10 uF -> 0.5 Hz (rounded in the data sheet).
  EXPECT_NEAR(p.bandwidth_hz(0.002e-6), 2487, 1);
  EXPECT_NEAR(p.bandwidth_hz(10e-6), 0.497, 0.001);
}

TEST(Profiles, Adxrs150MatchesAppendixA) {
  const auto p = io::load_profile("adxrs150");
  EXPECT_EQ(p.kind, sensor::SensorKind::gyroscope);
  EXPECT_FALSE(p.ratiometric);
  near_rel(p.range_si, 150 * kDeg);
  near_rel(p.sensitivity_V_per_si.min, 11.25e-3 / kDeg);
  near_rel(p.sensitivity_V_per_si.typ, 12.5e-3 / kDeg);
  near_rel(p.sensitivity_V_per_si.max, 13.75e-3 / kDeg);
  EXPECT_DOUBLE_EQ(p.zero_V.typ, 2.50);
  EXPECT_FALSE(p.zero_V.has_min());
  near_rel(p.zero_drift_over_temp_V.max, 0.300);
  near_rel(p.zero_drift_over_temp_V.min, -0.300);
  near_rel(p.sensitivity_supply_frac_per_V, 0.007);
  near_rel(p.null_supply_si_per_V, 1.0 * kDeg);
  near_rel(p.g_sensitivity_si_per_mps2, 0.2 * kDeg / kG);
  near_rel(p.noise_density_si_per_sqrt_hz, 0.05 * kDeg);
  near_rel(p.filter_R_ohm.typ, 180e3);
  near_rel(p.default_C_F, 22e-9);
  near_rel(p.resonant_frequency_hz, 14e3);
  near_rel(p.turn_on_time_s, 0.035);
  ASSERT_EQ(p.self_tests.size(), 2U);
  near_rel(p.self_tests[0].response_V.typ, -0.660);
  near_rel(p.self_tests[0].response_V.min, -1.0);
  near_rel(p.self_tests[0].response_V.max, -0.4);
  near_rel(p.self_tests[1].response_V.typ, 0.660);
  EXPECT_DOUBLE_EQ(p.self_tests[1].logic_high_min_V, 3.3);
  EXPECT_DOUBLE_EQ(p.self_tests[1].logic_low_max_V, 1.7);
  ASSERT_TRUE(p.temperature_sensor.has_value());
  EXPECT_DOUBLE_EQ(p.temperature_sensor->T_ref_K, 298.0);
  EXPECT_DOUBLE_EQ(p.temperature_sensor->V_at_ref, 2.50);
  near_rel(p.temperature_sensor->scale_V_per_K, 8.4e-3);
  EXPECT_DOUBLE_EQ(p.swing_low_V, 0.25);
  EXPECT_DOUBLE_EQ(p.swing_high_V, 4.75);
  EXPECT_TRUE(p.swing_high_tracks_supply);
  near_rel(p.reference_V.min, 2.45);
  near_rel(p.temp_max_K, 358.15);
  // Eval board: 22 nF -> the report's 40 Hz.
  EXPECT_NEAR(p.bandwidth_hz(22e-9), 40.19, 0.01);
}

TEST(Profiles, Adxrs300MarksAssumedFigures) {
  const auto p = io::load_profile("adxrs300");
  near_rel(p.range_si, 300 * kDeg);
  near_rel(p.sensitivity_V_per_si.typ, 5e-3 / kDeg);
  near_rel(p.sensitivity_V_per_si.min, 4.6e-3 / kDeg);  // -8 %
  near_rel(p.sensitivity_V_per_si.max, 5.4e-3 / kDeg);  // +8 %
  near_rel(p.noise_density_si_per_sqrt_hz, 0.1 * kDeg);
  near_rel(p.filter_R_ohm.typ, 180e3);
  ASSERT_TRUE(p.temperature_sensor.has_value());
  int assumed = 0, report = 0;
  bool r_assumed = false;
  for (const auto& [k, v] : p.provenance) {
    if (v.rfind("assumed", 0) == 0) ++assumed;
    if (v.rfind("report", 0) == 0) ++report;
    if (k == "filter_R_kohm") r_assumed = v.rfind("assumed", 0) == 0;
  }
  EXPECT_GE(assumed, 5);
  EXPECT_GE(report, 3);
  EXPECT_TRUE(r_assumed);
}

TEST(Profiles, TestBeds) {
  const auto tb = io::load_testbed("testbed-2007");
  EXPECT_EQ(tb.accelerometer.name, "ADXL203");
  EXPECT_EQ(tb.gyroscope.name, "ADXRS150");
  EXPECT_EQ(tb.accelerometer_profile, "adxl203");
  near_rel(tb.accel_C_F, 4.7e-6);
  near_rel(tb.gyro_C_F, 0.88e-6);
  EXPECT_EQ(tb.adc.bits, 10);
  EXPECT_DOUBLE_EQ(tb.adc.vref_V, 5.0);
  EXPECT_DOUBLE_EQ(tb.sample_interval_s, 0.165);
  EXPECT_DOUBLE_EQ(tb.sample_interval_max_s, 0.26);
  EXPECT_EQ(tb.calibration_points, 50);
  EXPECT_EQ(tb.channels.size(), 3U);
  const auto init = io::load_testbed("testbed-2007-initial");
  near_rel(init.accel_C_F, 0.1e-6);
  near_rel(init.gyro_C_F, 22e-9);
}

TEST(Profiles, ProfileDirHonoursEnvAndPaths) {
  const auto d = tmp_dir() / "envdir";
  fs::create_directories(d);
  std::ofstream(d / "mysensor.yaml") << kMinimal;
  ::setenv("MEMSNAV_PROFILE_DIR", d.c_str(), 1);
  EXPECT_EQ(io::profile_dir(), d);
  EXPECT_EQ(io::list_profiles(), std::vector<std::string>{"mysensor"});
  EXPECT_EQ(io::load_profile("mysensor").name, "X");
  EXPECT_THROW(io::load_profile("adxl203"), InputError);
  ::unsetenv("MEMSNAV_PROFILE_DIR");
  EXPECT_EQ(io::load_profile((d / "mysensor.yaml").string()).name, "X");  // explicit path
  EXPECT_EQ(io::load_profile("adxl203").name, "ADXL203");
  try {
    io::load_profile("no-such-sensor");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("adxl203"), std::string::npos) << "lists what is available: " << e.what();
  }
  EXPECT_THROW(io::load_profile("/nonexistent/x.yaml"), InputError);
}

TEST(ProfileErrors, MinimalIsValid) { EXPECT_EQ(io::parse_profile(kMinimal, "ok.yaml").name, "X"); }

TEST(ProfileErrors, UnknownKeyNamesLine) {
  expect_error(kMinimal + "sensitivity_mv_per_g: 3\n", "sensitivity_mv_per_g", 9, "unknown key");
  expect_error(kMinimal + "self_tests:\n  - pin: ST\n    response_mV: 1\n    colour: red\n", "self_tests[0].colour", 12);
  expect_error(kMinimal + "output_noise_mV_rms: {typ: 1, maxx: 3}\n", "output_noise_mV_rms.maxx", 9);
}

TEST(ProfileErrors, MissingRequired) {
  for (const std::string key : {"name", "datasheet", "axes", "range_g", "sensitivity_mV_per_g", "zero_V", "filter_R_kohm"}) {
    std::string t = kMinimal;
    const auto pos = t.find(key + ":");
    ASSERT_NE(pos, std::string::npos);
    t.erase(pos, t.find('\n', pos) - pos + 1);
    SCOPED_TRACE(key);
    expect_error(t, key.substr(0, 8), 0, "missing");
  }
  expect_error("name: X\n", "type", 0, "missing");
}

TEST(ProfileErrors, WrongTypes) {
  expect_error("type: accelerometer\nname: X\ndatasheet: d\naxes: [x]\nrange_g: lots\nsensitivity_mV_per_g: 1000\n"
               "zero_V: 2.5\nfilter_R_kohm: 32\n",
               "range_g", 5);
  expect_error(kMinimal + "ratiometric: yes\n", "ratiometric", 9);
  expect_error(kMinimal + "supply_V: [1, 2]\n", "supply_V", 9);
  expect_error(kMinimal + "noise_density_ug_per_sqrt_hz: .nan\n", "noise_density_ug_per_sqrt_hz", 9);
  expect_error("type: barometer\n", "type", 1);
  expect_error("type: testbed\n", "type", 1, "load_testbed");
  expect_error("- a\n- b\n", "", 0, "mapping");
  expect_error(kMinimal + "axes: [x]\n", "axes", 9, "duplicate");
  expect_error("type: accelerometer\nname: [unclosed\n", "", 0, "YAML syntax");
}

TEST(ProfileErrors, ImpossibleValues) {
  expect_error(kMinimal + "output_noise_mV_rms: {min: 3, max: 1}\n", "output_noise_mV_rms", 9, "min > max");
  expect_error(kMinimal + "cross_axis_pct: {min: 1, typ: 5, max: 3}\n", "cross_axis_pct", 9, "typ outside");
  std::string neg_r = kMinimal;
  neg_r.replace(neg_r.find("filter_R_kohm: 32"), 17, "filter_R_kohm: -32");
  expect_error(neg_r, "filter_R_kohm", 8, "> 0");
  expect_error(kMinimal + "zero_tempco_mg_per_degC: {typ_abs: -1}\n", "zero_tempco_mg_per_degC.typ_abs", 9);
  expect_error(kMinimal + "range_dps: 100\n", "range_dps", 9, "gyroscope");
  expect_error(kMinimal + "axis_to_axis_alignment_deg: -1\n", "axis_to_axis_alignment_deg", 9);
  expect_error(kMinimal + "format_version: 2\n", "format_version", 9);
  expect_error(kMinimal + "filter_C_uF: {min: 0.002, max: 10}\ndefault_C_uF: 22\n", "default_C", 0, "range");
  expect_error(kMinimal + "temperature_range_degC: {min: -300, max: 20}\n", "temperature_range_degC", 9);
  expect_error(kMinimal + "provenance: {range_dps: report}\n", "provenance.range_dps", 9);
  expect_error(kMinimal + "output_swing_low_V: {typ: 4}\noutput_swing_high_V: {typ: 3}\n", "output_swing_low_V", 0);
}

TEST(TestBedErrors, Cases) {
  const auto d = tmp_dir() / "tb";
  fs::create_directories(d);
  const std::string good =
      "type: testbed\nname: t\naccelerometer: adxl203\ngyroscope: adxrs150\naccel_C_uF: 4.7\ngyro_C_uF: 0.88\n"
      "adc: {bits: 10, vref_V: 5}\nsample_interval_s: 0.165\n";
  auto check = [&](const std::string& text, const std::string& field, std::size_t line) {
    const auto p = d / "t.yaml";
    std::ofstream(p) << text;
    try {
      (void)io::load_testbed(p.string());
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
      if (line) {
        EXPECT_EQ(e.line(), line) << e.what();
      }
    }
  };
  {
    const auto p = d / "ok.yaml";
    std::ofstream(p) << good;
    EXPECT_EQ(io::load_testbed(p.string()).adc.max_count(), 1023);
  }
  check(good + "adc_bits: 12\n", "adc_bits", 9);
  check("type: testbed\nname: t\naccelerometer: adxrs150\ngyroscope: adxrs150\naccel_C_uF: 4.7\ngyro_C_uF: 0.88\n"
        "adc: {bits: 10, vref_V: 5}\nsample_interval_s: 0.165\n",
        "accelerometer", 3);
  check("type: testbed\nname: t\naccelerometer: nosuch\ngyroscope: adxrs150\naccel_C_uF: 4.7\ngyro_C_uF: 0.88\n"
        "adc: {bits: 10, vref_V: 5}\nsample_interval_s: 0.165\n",
        "accelerometer", 3);
  check("type: testbed\nname: t\naccelerometer: adxl203\ngyroscope: adxrs150\naccel_C_uF: 47\ngyro_C_uF: 0.88\n"
        "adc: {bits: 10, vref_V: 5}\nsample_interval_s: 0.165\n",
        "accel_C", 0);  // 47 uF is outside the ADXL203's 0.002..10 uF
  check("type: testbed\nname: t\naccelerometer: adxl203\ngyroscope: adxrs150\naccel_C_uF: 4.7\ngyro_C_uF: 0.88\n"
        "adc: {bits: 0, vref_V: 5}\nsample_interval_s: 0.165\n",
        "adc.bits", 7);
  check("type: testbed\nname: t\naccelerometer: adxl203\ngyroscope: adxrs150\naccel_C_uF: 4.7\ngyro_C_uF: 0.88\n"
        "adc: {bits: 10}\nsample_interval_s: 0.165\n",
        "adc.vref_V", 7);
  check("type: testbed\nname: t\naccelerometer: adxl203\ngyroscope: adxrs150\naccel_C_uF: 4.7\n"
        "adc: {bits: 10, vref_V: 5}\nsample_interval_s: 0.165\n",
        "gyro_C", 0);
  check(good + "supply_V: 4\n", "supply_V", 9);  // the ADXRS150 needs 4.75..5.25 V
  check(good + "sample_interval_max_s: 0.1\n", "sample_interval_max_s", 9);
  check("type: accelerometer\n", "type", 1);
  // A sensor profile next to the test-bed file wins over the bundled one.
  std::ofstream(d / "adxl203.yaml") << kMinimal;
  {
    const auto p = d / "ok2.yaml";
    std::ofstream(p) << good;
    EXPECT_EQ(io::load_testbed(p.string()).accelerometer.name, "X");
  }
  fs::remove(d / "adxl203.yaml");
  EXPECT_EQ(io::load_testbed("testbed-2007").accelerometer.name, "ADXL203");  // bundled file unaffected
}
