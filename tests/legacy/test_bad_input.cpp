// Every bad-input case of issue 2: the error names file, line and field; through the CLI the exit status
// is 2 (InputError) with the message on stderr; no new output and no temporary is left, and the outputs
// of an earlier successful run are kept as they were (docs/pipeline.md, "Bad input").
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "legacy_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/legacy_folder.hpp"

namespace {

namespace fs = std::filesystem;
using memsnav::test::run_cli;
using memsnav::test::ScratchDir;
using memsnav::test::read_text;
using memsnav::test::write_text;

void write_good_folder(const fs::path& d) {
  write_text(d / "timing.txt", "0\n0.165\n0.33\n0.495\n");
  write_text(d / "accelx.txt", "512\n520\n505\n512\n");
  write_text(d / "accely.txt", "511\n509\n515\n511\n");
  write_text(d / "gyro.txt", "512\n530\n512\n512\n");
  write_text(d / "cal.txt", "2.5\n2.49\n2.502\n");
}

bool any_temporary_exists(const fs::path& d) {
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

bool any_output_exists(const fs::path& d) {
  for (const char* f : memsnav::io::legacy_files::kOutputs)
    if (fs::exists(d / f)) return true;
  // No temporaries either.
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

struct BadCase {
  const char* name;
  const char* file;      // file to overwrite ("" = none)
  const char* content;   // its new content
  const char* remove;    // file to delete ("" = none)
  const char* args;      // extra CLI args
  const char* err_file;  // expected InputError::file() basename
  std::size_t line;      // expected InputError::line()
  const char* field;     // expected InputError::field()
  const char* what;      // substring of the message
};

const BadCase kCases[] = {
    {"MalformedNumber", "accelx.txt", "512\n520\n5x2\n512\n", "", "", "accelx.txt", 3, "acc_x_counts", "not a number"},
    {"MalformedTime", "timing.txt", "0\n0.165\n0.33s\n0.495\n", "", "", "timing.txt", 3, "t_s", "not a number"},
    {"BlankLine", "accely.txt", "511\n\n515\n511\n", "", "", "accely.txt", 2, "acc_y_counts", "empty field"},
    {"CountAboveRange", "gyro.txt", "512\n1024\n512\n512\n", "", "", "gyro.txt", 2, "gyro_z_counts", "outside 0 .. 1023"},
    {"CountNegative", "accely.txt", "511\n-1\n515\n511\n", "", "", "accely.txt", 2, "acc_y_counts", "outside 0 .. 1023"},
    {"CountAboveRangeFor8Bits", "", "", "", "--bits 8", "accelx.txt", 1, "acc_x_counts", "outside 0 .. 255"},
    {"NonIntegerCount", "accely.txt", "511\n509\n515\n512.5\n", "", "", "accely.txt", 4, "acc_y_counts", "not an integer"},
    {"ShorterFile", "accely.txt", "511\n509\n515\n", "", "", "accely.txt", 4, "acc_y_counts", "different lengths"},
    {"LongerFile", "gyro.txt", "512\n530\n512\n512\n512\n", "", "", "gyro.txt", 5, "gyro_z_counts", "different lengths"},
    {"ShorterTiming", "timing.txt", "0\n0.165\n0.33\n", "", "", "accelx.txt", 4, "acc_x_counts", "different lengths"},
    {"NonIncreasingTime", "timing.txt", "0\n0.165\n0.1\n0.495\n", "", "", "timing.txt", 3, "t_s", "time goes backwards: 0.1 s after 0.165 s (line 2)"},
    {"DuplicatedTime", "timing.txt", "0\n0.165\n0.165\n0.495\n", "", "", "timing.txt", 3, "t_s", "duplicate timestamp 0.165 s, same as line 2"},
    {"NaNTime", "timing.txt", "0\nnan\n0.33\n0.495\n", "", "", "timing.txt", 2, "t_s", "not finite"},
    {"InfCount", "accelx.txt", "512\n520\ninf\n512\n", "", "", "accelx.txt", 3, "acc_x_counts", "not finite"},
    {"NaNCount", "gyro.txt", "512\n530\nNaN\n512\n", "", "", "gyro.txt", 3, "gyro_z_counts", "not finite"},
    {"EmptyCountFile", "accelx.txt", "", "", "", "accelx.txt", 1, "acc_x_counts", "empty file"},
    {"EmptyTiming", "timing.txt", "", "", "", "timing.txt", 1, "t_s", "empty file"},
    {"MissingChannelFile", "", "", "gyro.txt", "", "gyro.txt", 0, "", "cannot open"},
    {"MissingCal", "", "", "cal.txt", "", "cal.txt", 0, "", "missing calibration"},
    {"MalformedCal", "cal.txt", "2.5\n2.4q\n2.5\n", "", "", "cal.txt", 2, "acc_y_bias_V", "not a number"},
    {"ShortCal", "cal.txt", "2.5\n2.49\n", "", "", "cal.txt", 3, "gyro_bias_V", "expected three lines"},
    {"LongCal", "cal.txt", "2.5\n2.49\n2.5\n2.5\n", "", "", "cal.txt", 4, "", "more than three"},
    {"CalInCountsNotVolts", "cal.txt", "512\n511\n512\n", "", "", "cal.txt", 1, "acc_x_bias_V", "not counts"},
    {"NaNCal", "cal.txt", "2.5\n2.49\ninf\n", "", "", "cal.txt", 3, "gyro_bias_V", "not finite"},
    {"OnlyOneSample", "*", "", "", "", "timing.txt", 1, "t_s", "only one sample"},
    {"CalibrateFirstTooMany", "", "", "cal.txt", "--calibrate-first 10", "timing.txt", 4, "t_s", "needs 10 samples"},
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

void corrupt(const fs::path& d, const BadCase& c) {
  if (std::string(c.file) == "*") {  // every file cut to its first line
    for (const char* f : {"timing.txt", "accelx.txt", "accely.txt", "gyro.txt"}) {
      const std::string s = memsnav::test::read_text(d / f);
      write_text(d / f, s.substr(0, s.find('\n') + 1));
    }
    return;
  }
  if (*c.file) write_text(d / c.file, c.content);
  if (*c.remove) fs::remove(d / c.remove);
}

memsnav::io::LegacyProcessOptions options_for(const BadCase& c) {
  memsnav::io::LegacyProcessOptions o;
  const std::string a = c.args;
  if (a == "--bits 8") o.params.adc_bits = 8;
  if (a == "--calibrate-first 10") o.calibrate_first = 10;
  return o;
}

// Library level: exact file, line and field.
TEST_P(BadInput, ErrorNamesFileLineField) {
  const BadCase& c = GetParam();
  ScratchDir dir(std::string("lib_") + c.name);
  write_good_folder(dir.path());
  corrupt(dir.path(), c);
  try {
    memsnav::io::process_legacy_folder(dir.path(), dir.path(), options_for(c));
    FAIL() << "no error for " << c.name;
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(fs::path(e.file()).filename().string(), c.err_file) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
  }
  EXPECT_FALSE(any_output_exists(dir.path()));
}

// CLI level: outputs of an "earlier run" present (written here; FailedRunKeepsEarlierOutputs below uses a
// real earlier run), then the bad input: exit 2, message on stderr with file:line: field, nothing on
// stdout, no temporaries, and the earlier outputs untouched.
TEST_P(BadInput, CliExitsTwoAndKeepsEarlierOutputs) {
  const BadCase& c = GetParam();
  ScratchDir dir(std::string("cli_") + c.name);
  write_good_folder(dir.path());
  const std::string d = "'" + dir.path().string() + "'";
  for (const char* f : memsnav::io::legacy_files::kOutputs) write_text(dir.path() / f, std::string(f) + " of an earlier run\n");
  corrupt(dir.path(), c);
  const auto r = run_cli("process " + d + " --json " + c.args, dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  std::string where = std::string(c.err_file);
  if (c.line > 0) where += ":" + std::to_string(c.line);
  if (*c.field) where += ": field '" + std::string(c.field) + "'";
  EXPECT_NE(r.err.find(where), std::string::npos) << "expected '" << where << "' in: " << r.err;
  EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
  EXPECT_FALSE(any_temporary_exists(dir.path()));
  for (const char* f : memsnav::io::legacy_files::kOutputs)
    EXPECT_EQ(read_text(dir.path() / f), std::string(f) + " of an earlier run\n") << f;
}

INSTANTIATE_TEST_SUITE_P(Legacy, BadInput, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

// A failed run with --out keeps the outputs of an earlier good run there byte for byte (the new set is
// written beside them and swapped in only on success), and leaves the input untouched.
TEST(BadInputOut, FailedRunKeepsEarlierOutputs) {
  ScratchDir dir("out_keep");
  const fs::path in = dir.path() / "in", out = dir.path() / "out";
  fs::create_directories(in);
  write_good_folder(in);
  const auto ok = run_cli("process '" + in.string() + "' --out '" + out.string() + "'", dir.path());
  ASSERT_EQ(ok.status, 0) << ok.err;
  ASSERT_TRUE(fs::exists(out / "yposition.txt"));
  EXPECT_FALSE(fs::exists(in / "yposition.txt"));
  std::vector<std::string> before;
  for (const char* f : memsnav::io::legacy_files::kOutputs) before.push_back(read_text(out / f));
  write_text(in / "timing.txt", "0\n0.165\n0.165\n0.495\n");
  const auto bad = run_cli("process '" + in.string() + "' --out '" + out.string() + "'", dir.path());
  EXPECT_EQ(bad.status, 2);
  EXPECT_FALSE(any_temporary_exists(out));
  std::size_t k = 0;
  for (const char* f : memsnav::io::legacy_files::kOutputs) EXPECT_EQ(read_text(out / f), before[k++]) << f;
  for (const char* f : {"timing.txt", "accelx.txt", "accely.txt", "gyro.txt", "cal.txt"})
    EXPECT_TRUE(fs::exists(in / f)) << f;
}

// A bad command line is a usage error (64), not a crash: an unknown option, bits out of range.
TEST(BadInputOut, BadOptionsAreUsageErrors) {
  ScratchDir dir("usage");
  write_good_folder(dir.path());
  const std::string d = "'" + dir.path().string() + "'";
  EXPECT_EQ(run_cli("process " + d + " --bits 0", dir.path()).status, 64);
  EXPECT_EQ(run_cli("process " + d + " --threshold -1", dir.path()).status, 64);
  EXPECT_EQ(run_cli("process " + d + "/nonexistent", dir.path()).status, 64);
  EXPECT_FALSE(any_output_exists(dir.path()));
}

}  // namespace
