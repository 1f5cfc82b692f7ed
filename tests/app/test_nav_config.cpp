// io/nav_config: YAML -> NavConfig, the Kalibr imu.yaml as is, merging, and the errors that name the
// file, line and key; the bundled foot-mounted file equals the built-in defaults.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/data_dir.hpp"
#include "memsnav/io/nav_config.hpp"
#include "scratch.hpp"

using namespace memsnav;

namespace {

InputError error_of(const std::string& yaml) {
  try {
    (void)io::parse_nav_config(yaml, "cfg.yaml");
  } catch (const InputError& e) {
    return e;
  }
  return InputError("<none>", 0, "", "no error");
}

}  // namespace

TEST(NavConfig, KeysWithUnitsInSectionsSetTheFields) {
  const auto c = io::parse_nav_config(
      "gravity_mps2: 9.8029\nalign_s: 1.5\nfront_end:\n  adc_bits: 12\n  acc_sf_V_per_g: [0.9, 1.0, 1.1]\n"
      "  gyro_sf_V_per_dps: 0.0125\ndetector:\n  kind: shoe\n  window_samples: 7\n  threshold: 2.5e6\n"
      "aiding:\n  zupt_sigma_mps: 0.02\npdr:\n  weinberg_k: 0.5\n",
      "cfg.yaml");
  EXPECT_DOUBLE_EQ(c.gravity_mps2, 9.8029);
  EXPECT_DOUBLE_EQ(c.align_s, 1.5);
  EXPECT_EQ(c.front_end.adc_bits, 12);
  EXPECT_DOUBLE_EQ(c.front_end.acc_sf_V_per_g.z(), 1.1);
  EXPECT_DOUBLE_EQ(c.front_end.gyro_sf_V_per_dps.y(), 0.0125);
  EXPECT_EQ(c.detector.kind, "shoe");
  EXPECT_EQ(c.detector.window, 7U);
  EXPECT_DOUBLE_EQ(c.detector.threshold, 2.5e6);
  EXPECT_DOUBLE_EQ(c.aiding.zupt_sigma_mps, 0.02);
  EXPECT_DOUBLE_EQ(c.pdr.weinberg_k, 0.5);
  // Untouched fields keep the base's value.
  EXPECT_DOUBLE_EQ(c.aiding.zaru_sigma_radps, nav::NavConfig{}.aiding.zaru_sigma_radps);
}

TEST(NavConfig, KalibrImuYamlIsAcceptedAsIsAndMergesOverABase) {
  // What `memsnav allan --imu-yaml` writes (flat, Kalibr's keys, rostopic and update_rate).
  const std::string kalibr =
      "# Kalibr IMU noise model\n#Accelerometers\naccelerometer_noise_density: 2.000000e-03   # m/s^2/sqrt(Hz)\n"
      "accelerometer_random_walk: 3.000000e-04   # m/s^3/sqrt(Hz)\n#Gyroscopes\n"
      "gyroscope_noise_density: 4.000000e-05   # rad/s/sqrt(Hz)\ngyroscope_random_walk: 5.000000e-07   # "
      "rad/s^2/sqrt(Hz)\n"
      "rostopic: /imu0\nupdate_rate: 200   # Hz\n";
  nav::NavConfig base;
  base.detector.window = 9;
  base.rate_hz = 0.0;
  const auto c = io::parse_nav_config(kalibr, "imu.yaml", base);
  EXPECT_DOUBLE_EQ(c.noise.accelerometer_noise_density, 2e-3);
  EXPECT_DOUBLE_EQ(c.noise.accelerometer_random_walk, 3e-4);
  EXPECT_DOUBLE_EQ(c.noise.gyroscope_noise_density, 4e-5);
  EXPECT_DOUBLE_EQ(c.noise.gyroscope_random_walk, 5e-7);
  EXPECT_EQ(c.detector.window, 9U);  // from the base
  EXPECT_EQ(c.rate_hz, 0.0);         // update_rate is not the navigation rate
  // The same keys under noise: are the same.
  const auto d = io::parse_nav_config("noise:\n  gyroscope_noise_density: 4e-05\n", "n.yaml");
  EXPECT_DOUBLE_EQ(d.noise.gyroscope_noise_density, 4e-5);
}

TEST(NavConfig, ErrorsNameFileLineAndKey) {
  auto e = error_of("align_s: 1\ngravity_g: 1\n");
  EXPECT_EQ(e.file(), "cfg.yaml");
  EXPECT_EQ(e.line(), 2U);
  EXPECT_EQ(e.field(), "gravity_g");
  EXPECT_NE(e.message().find("gravity_mps2"), std::string::npos) << e.what();

  e = error_of("detector:\n  kind: shoe\n  window_ms: 20\n");
  EXPECT_EQ(e.line(), 3U);
  EXPECT_EQ(e.field(), "detector.window_ms");
  EXPECT_NE(e.message().find("wrong unit 'ms'"), std::string::npos) << e.what();

  e = error_of("detector:\n  window: 5\n");
  EXPECT_EQ(e.field(), "detector.window");
  EXPECT_NE(e.message().find("window_samples"), std::string::npos) << e.what();

  e = error_of("gravity_mps2: 9.8 m/s^2\n");
  EXPECT_EQ(e.field(), "gravity_mps2");
  EXPECT_NE(e.message().find("number alone"), std::string::npos) << e.what();

  e = error_of("aiding:\n  zupt_sigma_mps: 0\n");
  EXPECT_EQ(e.line(), 2U);
  EXPECT_NE(e.message().find("> 0"), std::string::npos) << e.what();

  e = error_of("frobnicate: 3\n");
  EXPECT_EQ(e.field(), "frobnicate");
  EXPECT_NE(e.message().find("gravity_mps2"), std::string::npos) << "lists the keys: " << e.what();

  e = error_of("zupt_sigma_mps: 0.1\n");
  EXPECT_NE(e.message().find("aiding"), std::string::npos) << e.what();

  e = error_of("detector:\n  kind: psychic\n");
  EXPECT_NE(e.message().find("adaptive"), std::string::npos) << e.what();

  e = error_of("detector:\n  window_samples: 2.5\n");
  EXPECT_EQ(e.field(), "detector.window_samples");

  e = error_of("align_s: 1\nalign_s: 2\n");
  EXPECT_EQ(e.line(), 2U);

  e = error_of("front_end:\n  acc_sf_V_per_g: [1, 2]\n");
  EXPECT_EQ(e.field(), "front_end.acc_sf_V_per_g");

  e = error_of("gravity_mps2: [1\n");
  EXPECT_NE(e.message().find("YAML syntax"), std::string::npos) << e.what();

  e = error_of("- a\n- b\n");
  EXPECT_NE(e.message().find("mapping"), std::string::npos) << e.what();
}

TEST(NavConfig, FormatReadsBackToTheSameConfiguration) {
  nav::NavConfig c;
  c.gravity_mps2 = 9.81744;
  c.front_end.acc_sf_V_per_g = Eigen::Vector3d(0.99, 1.01, 1.0);
  c.detector.kind = "shoe";
  c.detector.window = 11;
  c.noise.gyroscope_noise_density = 1.234567890123e-5;
  c.pdr.peak_mps2 = 1.7;
  const std::string text = io::format_nav_config(c);
  const auto back = io::parse_nav_config(text, "formatted");
  EXPECT_EQ(io::format_nav_config(back), text);
  EXPECT_EQ(back.detector.window, 11U);
  EXPECT_EQ(back.noise.gyroscope_noise_density, 1.234567890123e-5);
  EXPECT_EQ(back.front_end.acc_sf_V_per_g.x(), 0.99);
}

namespace {
// The built-in defaults with every value outside front_end changed (numbers x 1.25 or 0 -> 0.125, windows + 1, texts to
// "shoe", "window" or "rts"), as YAML: a base under which a key missing from a file shows.
std::string perturbed_defaults() {
  std::istringstream in(io::format_nav_config(nav::NavConfig{}));
  std::string line, out;
  bool front_end = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ') front_end = line == "front_end:";
    const auto colon = line.find(':');
    const auto hash = line.find('#');
    if (front_end || colon == std::string::npos || hash == std::string::npos || line.back() == ':') {
      if (!front_end) out += line + "\n";
      continue;
    }
    const std::string key = line.substr(0, colon + 1), value = line.substr(colon + 2, hash - colon - 5);
    // Texts: another valid value of their closed set.
    std::string changed = key == "align_gyro_bias:" ? "window" : key == "smoother:" ? "rts" : "shoe";
    try {
      std::size_t pos = 0;
      const double v = std::stod(value, &pos);
      changed = key.find("window") != std::string::npos ? std::to_string(static_cast<int>(v) + 1)
                                                        : std::to_string(v == 0.0 ? 0.125 : v * 1.25);
    } catch (const std::exception&) {
    }
    out += key + " " + changed + "\n";
  }
  return out;
}
}  // namespace

TEST(NavConfig, BundledFootMountedFileIsTheBuiltInDefault) {
  const auto p = io::resolve_nav_config("foot-mounted");
  EXPECT_EQ(p.filename(), "foot-mounted.yaml");
  const auto base = io::parse_nav_config(perturbed_defaults(), "perturbed");
  ASSERT_NE(io::format_nav_config(base), io::format_nav_config(nav::NavConfig{}));
  // Every key but the analog front end (not used by foot-mounted IMUs with SI channels) is in the file
  // with the built-in default's value.
  nav::NavConfig loaded = io::load_nav_config(p, base);
  loaded.front_end = nav::NavConfig{}.front_end;
  EXPECT_EQ(io::format_nav_config(loaded), io::format_nav_config(nav::NavConfig{}));
  EXPECT_THROW(io::resolve_nav_config("no-such-config"), InputError);
}

TEST(NavConfig, CliPrintsTheMergedConfigurationAndRefusesAWrongUnit) {
  const test::ScratchDir d("nav-config");
  {
    std::ofstream(d / "a.yaml") << "align_s: 2\ndetector:\n  window_samples: 8\n";
    std::ofstream(d / "b.yaml") << "align_s: 3\n";
    std::ofstream(d / "bad.yaml") << "# comment\ndetector:\n  min_still_ms: 20\n";
  }
  auto r = test::run_memsnav("navigate --print-config --config '" + (d / "a.yaml").string() + "' --config '" +
                             (d / "b.yaml").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("align_s: 3 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("window_samples: 8 "), std::string::npos) << r.out;
  r = test::run_memsnav("navigate '" + std::string(MEMSNAV_SOURCE_DIR) +
                        "/data/sample-run.csv' --method planar --config '" + (d / "bad.yaml").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("bad.yaml:3: field 'detector.min_still_ms'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min_still_s"), std::string::npos) << r.out;
}
