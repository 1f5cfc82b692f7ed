// CLI smoke tests for `memsnav profile` (and the help of `memsnav calib`) through the built executable.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iomanip>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include "scratch.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {
struct Run {
  int rc = -1;
  std::string out;  // stdout + stderr
};

// stdout + stderr of `memsnav ARGS` with the bundled profiles only (MEMSNAV_PROFILE_DIR cleared).
Run run(const std::string& args, const std::string& profile_dir = "") {
  memsnav::test::RunOptions o;
  o.env = "MEMSNAV_PROFILE_DIR=" + profile_dir;
  const auto c = memsnav::test::run_memsnav(args, o);
  return Run{c.rc, c.out};
}

fs::path dir() {
  static const memsnav::test::ScratchDir d("cli-sensor");
  return d.path();
}

}  // namespace

TEST(CliSensor, Help) {
  for (const char* c : {"profile --help", "calib --help", "calib bias --help", "calib tumble --help",
                        "calib gyro-rate --help", "calib rnull --help", "calib capacitor --help",
                        "calib nyquist --help", "profile show --help"}) {
    const auto r = run(c);
    EXPECT_EQ(r.rc, 0) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << c;
  }
}

TEST(CliSensor, ProfileListAndShow) {
  auto r = run("profile list");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("adxrs300"), std::string::npos);
  EXPECT_NE(r.out.find("testbed-2007-initial"), std::string::npos);
  r = run("profile show adxl203");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("min 960 / typ 1000 / max 1040 mV/g"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("110 ug/sqrt(Hz)"), std::string::npos) << r.out;
  r = run("profile show adxrs150 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["sensitivity_V_per_radps"]["typ"].get<double>(), 0.0125 * 180 / 3.141592653589793, 1e-12);
  EXPECT_DOUBLE_EQ(j["temperature_sensor"]["scale_V_per_K"].get<double>(), 0.0084);
  r = run("profile show testbed-2007");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("0.004887586 V/count"), std::string::npos) << r.out;
}

TEST(CliSensor, ProfileListJson) {
  const auto r = memsnav::test::run_memsnav("profile list --json", memsnav::test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  bool found = false;
  for (const auto& e : j) {
    EXPECT_TRUE(e["name"].is_string());
    EXPECT_TRUE(e["description"].is_string());
    if (e["name"] == "adxl203") {
      found = true;
      EXPECT_EQ(e["type"], "accelerometer");
    }
  }
  EXPECT_TRUE(found) << r.out;
}

TEST(CliSensor, BadProfileExit2NamesFileLineField) {
  const auto p = dir() / "broken.yaml";
  std::ofstream(p) << "type: gyroscope\nname: G\ndatasheet: d\naxes: [z]\nrange_dps: 100\n"
                      "sensitivity_mV_per_dps: {min: 14, typ: 12.5, max: 13}\nzero_V: 2.5\nfilter_R_kohm: 180\n";
  const auto r = run("profile show " + p.string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find(p.string() + ":6: field 'sensitivity_mV_per_dps'"), std::string::npos) << r.out;
  const auto missing = run("profile show no-such-profile");
  EXPECT_EQ(missing.rc, 2);
}

TEST(CliSensor, ListReportsBrokenFileAndKeepsGoing) {
  const auto d = dir() / "profdir";
  fs::create_directories(d);
  std::ofstream(d / "good.yaml") << "type: accelerometer\nname: X\ndescription: fine\ndatasheet: d\naxes: [x]\nrange_g: 2\n"
                                    "sensitivity_mV_per_g: 1000\nzero_V: 2.5\nfilter_R_kohm: 32\n";
  std::ofstream(d / "bad.yaml") << "type: accelerometer\nname: Y\nwat: 1\n";
  const auto [rc, out] = run("profile list", d.string());
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("good"), std::string::npos) << out;
  EXPECT_NE(out.find("bad.yaml:3: field 'wat'"), std::string::npos) << out;
}
