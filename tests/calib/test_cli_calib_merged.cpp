// `memsnav calib` after `calibrate` was folded into it: the old spellings name the new ones (exit 64),
// the merged bias and tumble commands take both former kinds of input with one formula, and request
// errors from the application layer come back naming the command-line option.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "memsnav/app/calib_tumble.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;

namespace {

using memsnav::test::CmdResult;
using memsnav::test::run_memsnav;

using memsnav::test::kSharedDataDir;

fs::path merged_scratch() {
  static const memsnav::test::ScratchDir d("cli-calib-merged");
  return d.path();
}

fs::path const_csv(const std::string& name, const std::string& channel, double value, int n = 40) {
  const auto p = merged_scratch() / name;
  std::ofstream f(p);
  f << std::setprecision(17) << "t_s," << channel << "\n";
  for (int i = 0; i < n; ++i) f << i * 0.165 << "," << value << "\n";
  return p;
}

nlohmann::json json_of(const CmdResult& r) { return nlohmann::json::parse(r.out.substr(r.out.find('{'))); }

}  // namespace

TEST(CliCalibMerged, OldCalibrateSpellingNamesTheNewCommand) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"bias still.csv --points 50", "use `memsnav calib bias FILE`"},
      {"tumble --plus p.csv --minus m.csv", "use `memsnav calib tumble --plus-file FILE --minus-file FILE --channel C`"},
      {"gyro-rate --still s.csv --rotating r.csv --rate-dps -2", "use `memsnav calib gyro-rate --still FILE --rotating FILE --rate-dps R`"},
      {"rnull --null0-V 2.57", "use `memsnav calib rnull --null0-V V`"},
      {"capacitor --profile adxrs150 --bandwidth-hz 1", "use `memsnav calib capacitor --profile P --bandwidth-hz F`"},
      {"nyquist --testbed testbed-2007", "use `memsnav calib nyquist`"},
      {"bias --help", "use `memsnav calib bias FILE`"},
  };
  for (const auto& [args, expect] : cases) {
    const CmdResult r = run_memsnav("calibrate " + args);
    EXPECT_EQ(r.rc, 64) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("memsnav calibrate was folded into memsnav calib: " + expect), std::string::npos) << args << "\n" << r.out;
  }
  const CmdResult all = run_memsnav("calibrate");
  EXPECT_EQ(all.rc, 64) << all.out;
  for (const char* n : {"calib bias", "calib tumble", "calib gyro-rate", "calib rnull", "calib capacitor", "calib nyquist"})
    EXPECT_NE(all.out.find(n), std::string::npos) << n << "\n" << all.out;
  const CmdResult sb = run_memsnav("calib still-bias x.csv --store s --serial u");
  EXPECT_EQ(sb.rc, 64) << sb.out;
  EXPECT_NE(sb.out.find("use `memsnav calib bias FILE`"), std::string::npos) << sb.out;
  // Hidden: neither appears in the help listings.
  const CmdResult help = run_memsnav("--help");
  EXPECT_EQ(help.out.find("\n  calibrate "), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("\n  calib "), std::string::npos) << help.out;
  const CmdResult chelp = run_memsnav("calib --help");
  EXPECT_EQ(chelp.out.find("still-bias"), std::string::npos) << chelp.out;
  for (const char* s : {"bias", "tumble", "gyro-rate", "rate-table", "multi-position", "thermal", "apply", "simulate", "rnull",
                        "capacitor", "nyquist"})
    EXPECT_NE(chelp.out.find(std::string("  ") + s), std::string::npos) << s << "\n" << chelp.out;
}

TEST(CliCalibMerged, BiasTakesTestBedAndImuRecordings) {
  // Test-bed CSV: the report's step 1 (gyro first, then accelerometers), method bias-average.
  const auto tb = merged_scratch() / "still.csv";
  {
    std::ofstream f(tb);
    f << "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n";
    for (int i = 0; i < 100; ++i) f << i * 0.165 << "," << (i < 50 ? 500 : 510) << ",508," << (i < 50 ? 533 : 540) << "\n";
  }
  const CmdResult a = run_memsnav("calib bias " + tb.string() + " --json");
  ASSERT_EQ(a.rc, 0) << a.out;
  const auto ja = json_of(a);
  EXPECT_EQ(ja["method"], "bias-average");
  EXPECT_DOUBLE_EQ(ja["channels"][0]["mean"].get<double>(), 533.0);  // gyro over frames 0..49
  EXPECT_DOUBLE_EQ(ja["channels"][1]["mean"].get<double>(), 510.0);  // acc over frames 50..99
  // IMU recording (MPU6050 CSV): gyro bias triad = mean of the whole still file, computed here independently.
  const std::string f = kSharedDataDir + "/mpu6050-set2/unmoved-with-x-pointing-forward/mpu6050.csv";
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  double sum[3] = {0, 0, 0};
  std::size_t n = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string tok;
    std::vector<double> v;
    while (std::getline(ss, tok, ',')) v.push_back(std::stod(tok));
    ASSERT_EQ(v.size(), 8U) << line;
    for (int k = 0; k < 3; ++k) sum[k] += v[static_cast<std::size_t>(4 + k)];
    ++n;
  }
  const CmdResult b = run_memsnav("calib bias " + f + " --json");
  ASSERT_EQ(b.rc, 0) << b.out;
  const auto jb = json_of(b);
  EXPECT_EQ(jb["method"], "still-bias");
  EXPECT_EQ(jb["format"], "mpu6050");
  EXPECT_EQ(jb["samples"].get<std::size_t>(), n);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(jb["gyro_bias_raw"][static_cast<std::size_t>(k)].get<double>(), sum[k] / static_cast<double>(n), 1e-9) << k;
  // --points N on an IMU recording averages the first N samples only.
  const CmdResult c = run_memsnav("calib bias " + f + " --json --points 100");
  ASSERT_EQ(c.rc, 0) << c.out;
  EXPECT_EQ(json_of(c)["points"].get<int>(), 100);
  EXPECT_NE(json_of(c)["gyro_bias_raw"][0].get<double>(), jb["gyro_bias_raw"][0].get<double>());
}

TEST(CliCalibMerged, TumbleFilesAndReadingsShareOneFormula) {
  const auto plus = const_csv("tplus.csv", "acc_x_V", 3.47);
  const auto minus = const_csv("tminus.csv", "acc_x_V", 1.51);
  const CmdResult f = run_memsnav("calib tumble --plus-file " + plus.string() + " --minus-file " + minus.string() + " --channel acc_x_V --json");
  ASSERT_EQ(f.rc, 0) << f.out;
  const CmdResult r = run_memsnav("calib tumble --plus 3.47 --minus 1.51 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto jf = json_of(f), jr = json_of(r);
  EXPECT_DOUBLE_EQ(jf["sf_V_per_g"].get<double>(), jr["axes"][0]["scale_per_g"].get<double>());
  EXPECT_DOUBLE_EQ(jf["bias_V"].get<double>(), jr["axes"][0]["bias"].get<double>());
  EXPECT_NEAR(jf["sf_V_per_g"].get<double>(), 0.98, 1e-12);
  // One recording per pose cannot be mixed with the other ways in.
  const CmdResult mix = run_memsnav("calib tumble --plus-file " + plus.string() + " --minus-file " + minus.string() + " --plus 3.4 --minus 1.5");
  EXPECT_EQ(mix.rc, 64) << mix.out;  // a contradictory request is a usage error
  EXPECT_EQ(mix.out.rfind("--plus-file: ", 0), 0u) << mix.out;
  const CmdResult none = run_memsnav("calib tumble");
  EXPECT_EQ(none.rc, 64) << none.out;
  EXPECT_NE(none.out.find("nothing to calibrate"), std::string::npos) << none.out;
}

TEST(CliCalibMerged, RequestErrorsNameTheOption) {
  const auto still = const_csv("gs.csv", "gyro_z_V", 2.6);
  struct Case {
    std::string args, option;
  };
  const std::vector<Case> cases = {
      {"calib gyro-rate --still " + still.string() + " --rotating " + still.string() + " --rate-dps 0 --channel gyro_z_V", "--rate-dps"},
      {"calib bias " + still.string() + " --store " + (merged_scratch() / "st").string(), "--serial"},
      {"calib tumble --recording " + still.string() + " --axes 4", "--axes"},
      {"calib tumble --plus 3,3 --minus 1", "--minus"},
      {"calib tumble --recording " + still.string() + " --acc-cols gyro_z_V --duplicates maybe", "--duplicates"},
      {"calib rnull --null0-V 2.5 --null1-V 2.5", "--null1-V"},
      {"calib nyquist --profile adxl203 --C-uF 4.7", "--rate-hz"},
      {"calib thermal " + still.string() + " --col gyro_z_V --temp-col gyro_z_V --temp-unit F", "--temp-unit"},
      {"calib simulate nothing --out " + (merged_scratch() / "x").string(), "KIND"},
  };
  for (const auto& c : cases) {
    const CmdResult r = run_memsnav(c.args);
    EXPECT_EQ(r.rc, 64) << c.args << "\n" << r.out;  // usage error, the option named first
    EXPECT_EQ(r.out.rfind(c.option + ": ", 0), 0u) << c.args << "\n" << r.out;
  }
}

TEST(AppCalibTumble, RequestErrorNamesTheField) {
  memsnav::app::TumbleRequest q;
  q.plus = {3.0, 3.0};
  q.minus = {1.0};
  try {
    (void)memsnav::app::calib_tumble(q);
    FAIL() << "no error";
  } catch (const memsnav::app::RequestError& e) {
    EXPECT_EQ(e.field(), "minus");
  }
  q.minus = {1.0, 1.2};
  q.zero = {2.0};
  try {
    (void)memsnav::app::calib_tumble(q);
    FAIL() << "no error";
  } catch (const memsnav::app::RequestError& e) {
    EXPECT_EQ(e.field(), "zero");
  }
  q.zero = {2.1, 2.0};
  const auto r = memsnav::app::calib_tumble(q);
  ASSERT_TRUE(r.readings.has_value());
  EXPECT_NEAR(r.readings->axis[1].scale_per_g, 0.9, 1e-12);
  EXPECT_NEAR(r.readings->axis[0].zero_g_mismatch, 0.1, 1e-12);
}
