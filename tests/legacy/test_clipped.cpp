// A count at an ADC rail (0 or 1023 on the 10-bit test bed) is not a measurement: every result that
// consumes such samples says how many were clipped and where (text and --json), through the CLI.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "legacy_test_util.hpp"

namespace {

using memsnav::test::run_cli;
using memsnav::test::ScratchDir;
using memsnav::test::write_text;

void write_folder(const std::filesystem::path& d, const std::string& accx) {
  write_text(d / "timing.txt", "0\n0.165\n0.33\n0.495\n0.66\n");
  write_text(d / "accelx.txt", accx);
  write_text(d / "accely.txt", "511\n509\n515\n511\n510\n");
  write_text(d / "gyro.txt", "512\n530\n512\n512\n512\n");
  write_text(d / "cal.txt", "2.5\n2.49\n2.502\n");
}

TEST(Clipped, ProcessReportsClippedSamplesInTextAndJson) {
  ScratchDir dir("clipped");
  write_folder(dir.path(), "512\n1023\n505\n0\n512\n");
  const std::string d = "'" + dir.path().string() + "'";
  for (const std::string method : {"legacy", "planar"}) {
    const std::string out = method == "legacy" ? "" : " --out '" + (dir.path() / "o").string() + "'";
    const auto j = run_cli("process " + d + " --json --method " + method + out, dir.path());
    ASSERT_EQ(j.status, 0) << j.err;
    const auto v = nlohmann::json::parse(j.out);
    EXPECT_EQ(v["clipped"]["samples"], 2) << j.out;
    EXPECT_EQ(v["clipped"]["of"], 5) << j.out;
    EXPECT_EQ(v["clipped"]["per_channel"]["acc_x_counts"], 2) << j.out;
    ASSERT_EQ(v["clipped"]["first"].size(), 2u);
    EXPECT_EQ(v["clipped"]["first"][0]["index"], 1);
    EXPECT_DOUBLE_EQ(v["clipped"]["first"][0]["t_s"].get<double>(), 0.165);
    const auto t = run_cli("process " + d + " --method " + method + out, dir.path());
    ASSERT_EQ(t.status, 0) << t.err;
    EXPECT_NE(t.out.find("Warning: 2 of 5 samples clipped (acc_x_counts 2), first at t = 0.165 s (sample 2"),
              std::string::npos)
        << t.out;
  }
}

TEST(Clipped, CleanFolderSaysNothingAndJsonCarriesZero) {
  ScratchDir dir("unclipped");
  write_folder(dir.path(), "512\n520\n505\n512\n512\n");
  const std::string d = "'" + dir.path().string() + "'";
  const auto t = run_cli("process " + d, dir.path());
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_EQ(t.out.find("Warning"), std::string::npos) << t.out;
  const auto j = run_cli("process " + d + " --json", dir.path());
  EXPECT_EQ(nlohmann::json::parse(j.out)["clipped"]["samples"], 0);
}

}  // namespace
