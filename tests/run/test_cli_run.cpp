// `memsnav run` end to end through the built executable (MEMSNAV_EXE).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include "cli_run.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

fs::path work(const std::string& name) {
  static const memsnav::test::ScratchDir root("cli-run");
  const auto d = root / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `memsnav run ARGS` with stdout and stderr apart; dir is the test's working folder (unused by the runner).
Result run(const std::string& args, const fs::path& /*dir*/) {
  memsnav::test::RunOptions o;
  o.streams = memsnav::test::Streams::separate;
  const auto c = memsnav::test::run_memsnav("run " + args, o);
  return Result{c.rc, c.out, c.err};
}

std::size_t count_lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(CliRun, DefaultBundledRecordingPrintsFinalPosition) {
  const auto d = work("default");
  const auto r = run("--runs-dir '" + (d / "runs").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("Final position: X = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" m, heading = "), std::string::npos);
  EXPECT_NE(r.out.find("(120 samples)"), std::string::npos) << r.out;
  // Tethered: position while gathering (every 10 samples) and the LED states on stderr.
  EXPECT_NE(r.out.find("sample 10: X = "), std::string::npos);
  EXPECT_NE(r.err.find("[calibrating_gyro] LED blue on"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[gathering] LED blue blinking"), std::string::npos);
  std::size_t folders = 0;
  for (const auto& e : fs::directory_iterator(d / "runs")) {
    ++folders;
    EXPECT_TRUE(fs::exists(e.path() / "run.json"));
    EXPECT_TRUE(fs::exists(e.path() / "run.db"));     // the run store by default
    EXPECT_FALSE(fs::exists(e.path() / "raw.csv"));   // the report's files only with --legacy-files
    EXPECT_FALSE(fs::exists(e.path() / "timing.txt"));
    EXPECT_NE(r.out.find(e.path().filename().string()), std::string::npos);  // "Run folder: ..."
  }
  EXPECT_EQ(folders, 1U);
}

TEST(CliRun, JsonParsesAndMatchesRunJson) {
  const auto d = work("json");
  const auto r = run("--json --out '" + (d / "r").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["result"]["samples"], 120);
  EXPECT_EQ(j["points"], 50);
  EXPECT_EQ(j["testbed"], "testbed-2007");
  EXPECT_EQ(j["mode"], "tethered");
  EXPECT_EQ(j, nlohmann::json::parse(slurp(d / "r" / "run.json")));
  EXPECT_TRUE(r.err.empty()) << r.err;  // --json: no chatter
}

TEST(CliRun, StandaloneStoresAndPrintsOnlyTheEnd) {
  const auto d = work("standalone");
  const auto r = run("--mode standalone --samples 50 --points 20 --out '" + (d / "r").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 2U) << r.out;  // final position + run folder
  EXPECT_EQ(r.out.rfind("Final position: ", 0), 0U);
  EXPECT_NE(r.out.find("(50 samples)"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "r" / "run.json"));
  EXPECT_EQ(j["mode"], "standalone");
  EXPECT_EQ(j["points"], 20);
  EXPECT_EQ(j["samples_requested"], 50);
}

TEST(CliRun, ReplaysItsOwnRawCsvAndLegacyFolder) {
  const auto d = work("replay");
  const auto a = run("--mode standalone --legacy-files --out '" + (d / "a").string() + "'", d);
  ASSERT_EQ(a.rc, 0) << a.err;
  const auto b = run("--mode standalone --source csv:'" + (d / "a" / "raw.csv").string() + "' --out '" +
                         (d / "b").string() + "'",
                     d);
  ASSERT_EQ(b.rc, 0) << b.err;
  EXPECT_EQ(a.out.substr(0, a.out.find('\n')), b.out.substr(0, b.out.find('\n')));  // same final line
  const auto c = run("--mode standalone --points 5 --source '" + (d / "a").string() + "' --out '" + (d / "c").string() + "'", d);
  ASSERT_EQ(c.rc, 0) << c.err;
  EXPECT_NE(c.out.find("(110 samples)"), std::string::npos) << c.out;
}

TEST(CliRun, BadInputExitsTwoNamingTheProblemAndStoresNothing) {
  const auto d = work("bad");
  const auto runs = d / "runs";
  auto r = run("--source csv:/no/such/recording.csv --runs-dir '" + runs.string() + "'", d);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("/no/such/recording.csv"), std::string::npos) << r.err;
  // A recording with a duplicated timestamp at line 9.
  std::ofstream(d / "dup.csv") << "# adc_bits: 10\nt_s,acc_x_counts,acc_y_counts,gyro_z_counts\n"
                                  "0,512,512,512\n0.165,512,512,512\n0.33,512,512,512\n0.495,512,512,512\n"
                                  "0.66,512,512,512\n0.66,512,512,512\n";
  r = run("--points 2 --source '" + (d / "dup.csv").string() + "' --runs-dir '" + runs.string() + "'", d);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("dup.csv:8: field 't_s': duplicate timestamp"), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(runs) || fs::is_empty(runs));
  // Missing channel.
  std::ofstream(d / "nogyro.csv") << "t_s,acc_x_counts,acc_y_counts\n0,1,2\n";
  r = run("--source '" + (d / "nogyro.csv").string() + "' --runs-dir '" + runs.string() + "'", d);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("gyro_z_counts"), std::string::npos) << r.err;
  // Unknown scheme / bad option value.
  r = run("--source nosuch:x", d);
  EXPECT_EQ(r.rc, 2);
  r = run("--mode wireless", d);
  EXPECT_EQ(r.rc, 64);
  EXPECT_TRUE(!fs::exists(runs) || fs::is_empty(runs));
}

TEST(CliRun, HelpStatesUnitsAndDefaults) {
  const auto d = work("help");
  const auto r = run("--help", d);
  EXPECT_EQ(r.rc, 0);
  for (const char* s : {"--source", "--points", "--samples", "--mode", "--runs-dir", "--out", "--json", "--seed",
                        "--start-delay", "--auto-start", "m/s^2", "default"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(CliRun, MethodPlanarRunsAndUnknownMethodListsTheNavigators) {
  const auto d = work("method");
  auto r = run("--mode standalone --method planar --out '" + (d / "p").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.rfind("Final position: X = ", 0), 0U) << r.out;
  EXPECT_NE(r.out.find("(120 samples, method planar)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "p" / "trajectory.csv"));
  const auto j = nlohmann::json::parse(slurp(d / "p" / "run.json"));
  EXPECT_EQ(j["method"], "planar");
  // The default is still the report's pipeline, with its final line unchanged.
  r = run("--mode standalone --out '" + (d / "l").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.rfind("Final position: X = 4.4598 m, Y = 0.5242 m, heading = 89.48 deg (120 samples)\n", 0), 0U)
      << r.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(d / "l" / "run.json"))["method"], "legacy");
  // An unknown name: a usage error (exit 64) naming the option first and every navigator.
  r = run("--method nosuch --out '" + (d / "n").string() + "'", d);
  EXPECT_EQ(r.rc, 64);
  EXPECT_EQ(r.err.rfind("--method: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("nosuch"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("legacy, planar"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "n"));
}

// A count at the ADC rail is flagged in the run's result: run.json "clipped" and a warning line.
TEST(CliRun, ClippedCountsAreReportedInRunJsonAndText) {
  const auto d = work("clipped");
  const fs::path in = d / "in";
  fs::create_directories(in);
  std::string t, ax, ay, g;
  for (int i = 0; i < 12; ++i) {
    t += std::to_string(0.165 * i) + "\n";
    ax += (i == 9 ? "1023" : "512") + std::string("\n");
    ay += "511\n";
    g += "512\n";
  }
  std::ofstream(in / "timing.txt") << t;
  std::ofstream(in / "accelx.txt") << ax;
  std::ofstream(in / "accely.txt") << ay;
  std::ofstream(in / "gyro.txt") << g;
  const auto r = run("--source 'legacy:" + in.string() + "' --points 2 --out '" + (d / "r").string() + "'", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("Warning: 1 of 12 samples clipped (acc_x_counts 1), first at t = 1.485 s (sample 10"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "r" / "run.json"));
  EXPECT_EQ(j["clipped"]["samples"], 1);
  EXPECT_EQ(j["clipped"]["first"][0]["index"], 9);
}
