// Scripted-path YAML (io::parse_scenario), `memsnav simulate` and the "sim:" source scheme.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/csv_recording.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/scenario_yaml.hpp"
#include "memsnav/io/table_reader.hpp"
#include "scratch.hpp"
#include "cli_run.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {

// stdout + stderr of `memsnav ARGS`; *status gets the exit status.
std::string run_cmd(const std::string& args, int* status) {
  const auto r = memsnav::test::run_memsnav(args);
  *status = r.rc;
  return r.out;
}

fs::path tmpdir(const std::string& name) {
  static const memsnav::test::ScratchDir root("sim");
  const fs::path d = root / name;
  fs::remove_all(d);
  return d;
}

void expect_input_error(const std::string& yaml, std::size_t line, const std::string& field) {
  try {
    (void)io::parse_scenario(yaml, "t.yaml");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.yaml");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

}  // namespace

TEST(ScenarioYaml, BundledScenariosLoadAndSquareMatchesTheBuiltIn) {
  for (const char* f : {"square.yaml", "rotary-pm90.yaml", "corridor-l.yaml"}) {
    const io::ScenarioSpec s = io::load_scenario(std::string(MEMSNAV_SOURCE_DIR) + "/scenarios/" + f);
    EXPECT_FALSE(s.segments.empty()) << f;
    (void)s.make();
  }
  const auto yaml = io::load_scenario(std::string(MEMSNAV_SOURCE_DIR) + "/scenarios/square.yaml").make();
  const auto builtin = sim::make_named("square");
  ASSERT_NEAR(yaml->duration_s(), builtin->duration_s(), 1e-12);
  for (double t = 0; t < yaml->duration_s(); t += 0.37) {
    EXPECT_NEAR((yaml->at(t).p_nb_n - builtin->at(t).p_nb_n).norm(), 0.0, 1e-12) << t;
    EXPECT_NEAR((yaml->at(t).a_nb_n - builtin->at(t).a_nb_n).norm(), 0.0, 1e-12) << t;
  }
  const auto rot = io::load_scenario(std::string(MEMSNAV_SOURCE_DIR) + "/scenarios/rotary-pm90.yaml").make();
  double peak = 0;
  for (double t = 0; t < rot->duration_s(); t += 0.1) peak = std::max(peak, rot->at(t).heading_rad);
  EXPECT_NEAR(peak, units::deg_to_rad(90), 1e-9);
  EXPECT_NEAR(rot->at(1e9).heading_rad, 0.0, 1e-12);
}

TEST(ScenarioYaml, ParsesAllSegmentKindsWithDefaults) {
  const auto s = io::parse_scenario(
      "name: t\npreroll_s: 5\nsegments:\n  - move: {dx_m: 1, duration_s: 4}\n  - turn: {angle_deg: -45, rate_dps: 15}\n"
      "  - wait: {duration_s: 2}\n",
      "t.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.common.preroll_s, 5.0);
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_EQ(s.segments[0].ramp_s, 1.0);
  EXPECT_EQ(s.segments[1].ramp_s, 0.5);
  EXPECT_NEAR(s.segments[1].angle_rad, units::deg_to_rad(-45), 1e-15);
  const auto tr = s.make();
  EXPECT_NEAR(tr->at(1e9).p_nb_n.x(), 1.0, 1e-12);
  EXPECT_NEAR(tr->at(1e9).heading_rad, units::deg_to_rad(-45), 1e-12);
}

TEST(ScenarioYaml, BadInputNamesLineAndKey) {
  expect_input_error("segments:\n  - move: {dx_m: 1, duration_s: 4, speed: 3}\n", 2, "segments[0].move.speed");
  expect_input_error("segments:\n  - jump: {duration_s: 4}\n", 2, "segments[0].jump");
  expect_input_error("segments:\n  - wait: {duration_s: -1}\n", 2, "segments[0].wait.duration_s");
  expect_input_error("segments:\n  - wait: {duration_s: nan}\n", 2, "segments[0].wait.duration_s");
  expect_input_error("segments:\n  - move: {dx_m: 1}\n", 2, "segments[0].move.duration_s");
  expect_input_error("segments:\n  - move: {dx_m: 1, duration_s: 2, ramp_s: 1.5}\n", 2, "segments[0].move.ramp_s");
  expect_input_error("segments:\n  - turn: {angle_deg: 90, rate_dps: 0}\n", 2, "segments[0].turn.rate_dps");
  expect_input_error("preroll_s: 1\nbogus: 2\nsegments:\n  - wait: {duration_s: 1}\n", 2, "bogus");
  expect_input_error("preroll_s: 1\n", 1, "segments");
  expect_input_error("segments: []\n", 1, "segments");
  expect_input_error("type: testbed\nsegments:\n  - wait: {duration_s: 1}\n", 1, "type");
  expect_input_error("segments:\n  - wait: {duration_s: 1}\n    move: {duration_s: 1}\n", 2, "segments[0]");
  EXPECT_THROW((void)io::load_scenario("/nonexistent/x.yaml"), InputError);
}

TEST(SimulateCli, WritesCsvLegacyAndTruthThatReadBack) {
  const fs::path d = tmpdir("cli");
  int st = 0;
  const std::string out = run_cmd("simulate cart-x --seed 5 --format both --quiet --out " + d.string(), &st);
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("frames"), std::string::npos);
  ASSERT_TRUE(fs::exists(d / "recording.csv"));
  ASSERT_TRUE(fs::exists(d / "truth.csv"));
  ASSERT_TRUE(fs::exists(d / "timing.txt"));
  io::CsvRecordingSource src(d / "recording.csv");
  EXPECT_EQ(src.info().device, "sim:cart-x seed=5");
  EXPECT_EQ(src.layout().channels[0].name, "acc_x_counts");
  Frame f;
  std::size_t n = 0;
  while (src.next(f)) ++n;
  EXPECT_GT(n, 200u);
  io::LegacyFolderReader lr(d);
  io::LegacySample ls;
  std::size_t nl = 0;
  while (lr.next(ls)) ++nl;
  EXPECT_EQ(nl, n);
  // Truth: same rows, ends 1 m forward.
  std::ifstream tin(d / "truth.csv");
  std::string line, last, header;
  std::size_t nt = 0;
  while (std::getline(tin, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = line;
      continue;
    }
    last = line;
    ++nt;
  }
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,vx_mps,vy_mps,ax_mps2,ay_mps2,heading_deg,rate_dps", 0), 0u);
  EXPECT_EQ(nt, n);
  const auto c1 = last.find(','), c2 = last.find(',', c1 + 1);
  EXPECT_NEAR(std::stod(last.substr(c1 + 1, c2 - c1 - 1)), 1.0, 1e-9);
  // Same seed -> byte-identical recording.
  const fs::path d2 = tmpdir("cli2");
  ASSERT_EQ((run_cmd("simulate cart-x --seed 5 --quiet --out " + d2.string(), &st), st), 0);
  std::ifstream a(d / "recording.csv"), b(d2 / "recording.csv");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  fs::remove_all(d);
  fs::remove_all(d2);
}

TEST(SimulateCli, OptionsAndBadInput) {
  const fs::path d = tmpdir("cli3");
  int st = 0;
  std::string out = run_cmd("simulate stationary --duration-s 10 --errors none --enable white_noise --quiet --out " +
                                d.string(),
                            &st);
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("white_noise"), std::string::npos);
  EXPECT_NE(out.find("adc_quantisation"), std::string::npos) << "forced on for files";
  out = run_cmd("simulate --yaml " + std::string(MEMSNAV_SOURCE_DIR) + "/scenarios/corridor-l.yaml --samples 50 --quiet --out " +
                    d.string(),
                &st);
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("simulated 50 frames"), std::string::npos) << out;
  out = run_cmd("simulate stationary --errors list --out " + d.string(), &st);
  EXPECT_EQ(st, 0);
  EXPECT_NE(out.find("bias_instability"), std::string::npos);
  EXPECT_EQ((run_cmd("simulate nowhere --out " + d.string(), &st), st), 2);
  out = run_cmd("simulate stationary --enable cosmic_rays --out " + d.string(), &st);
  EXPECT_EQ(st, 2);
  EXPECT_NE(out.find("cosmic_rays"), std::string::npos);
  EXPECT_EQ((run_cmd("simulate stationary --format xml --out " + d.string(), &st), st), 2);
  EXPECT_EQ((run_cmd("simulate /nonexistent/p.yaml --out " + d.string(), &st), st), 2);
  fs::remove_all(d);
}

TEST(SimulateCli, RunTakesASimSource) {
  const fs::path d = tmpdir("run");
  int st = 0;
  const std::string out =
      run_cmd("run --source sim:stationary,errors=report,unit=2 --seed 9 --samples 60 --mode standalone --out " + d.string(), &st);
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("Final position"), std::string::npos) << out;
  EXPECT_EQ((run_cmd("run --source sim:stationary,color=red --samples 10 --out " + d.string() + "x", &st), st), 2);
  fs::remove_all(d);
  fs::remove_all(d.string() + "x");
}
