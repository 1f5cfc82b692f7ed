// `memsnav process` on a recording that is not a legacy folder: the CSV recording goes through
// open_source and the conversion stage into the legacy navigator, and must give what the report's
// pipeline gives on the legacy folder `memsnav run` stores from the same recording (two independent
// paths: the folder's five-step pipeline vs the navigator seam with the test bed's Start calibration).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;
using memsnav::test::Streams;

namespace {
const fs::path kSampleRun = fs::path(MEMSNAV_SOURCE_DIR) / "data/sample-run.csv";

nlohmann::json process_json(const std::string& args) {
  const auto r = run_memsnav("process " + args + " --json", Streams::stdout_only);
  EXPECT_EQ(r.rc, 0) << r.out;
  return r.rc == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}
}  // namespace

TEST(ProcessSources, CsvRecordingMatchesThePipelineOnTheRunFolder) {
  const memsnav::test::ScratchDir d("nav-process-sources");
  const auto run = run_memsnav("run --legacy-files --source '" + kSampleRun.string() + "' --out '" + (d / "run").string() + "'");
  ASSERT_EQ(run.rc, 0) << run.out;
  const auto folder = process_json("'" + (d / "run").string() + "' --out '" + (d / "pf").string() + "'");
  const auto csv = process_json("'" + kSampleRun.string() + "' --out '" + (d / "pc").string() + "'");
  ASSERT_TRUE(folder.contains("x_m") && csv.contains("x_m"));
  EXPECT_EQ(csv["samples"], folder["samples"]);
  EXPECT_NEAR(csv["x_m"].get<double>(), folder["x_m"].get<double>(), 1e-9);
  EXPECT_NEAR(csv["y_m"].get<double>(), folder["y_m"].get<double>(), 1e-9);
  EXPECT_NEAR(csv["heading_deg"].get<double>(), folder["heading_deg"].get<double>(), 1e-9);
  EXPECT_TRUE(fs::exists(d / "pc" / "trajectory.csv"));
}

TEST(ProcessSources, RecordingWithoutOutOrTooShortIsRefused) {
  const memsnav::test::ScratchDir d("nav-process-sources-bad");
  const auto no_out = run_memsnav("process '" + kSampleRun.string() + "'");
  EXPECT_EQ(no_out.rc, 64) << no_out.out;  // a request error is a usage error naming the option
  EXPECT_NE(no_out.out.find("--out"), std::string::npos) << no_out.out;
  const auto few = run_memsnav("process '" + kSampleRun.string() + "' --calibrate-first 100000 --out '" +
                               (d / "p").string() + "'");
  EXPECT_EQ(few.rc, 2) << few.out;
  EXPECT_FALSE(fs::exists(d / "p" / "trajectory.csv"));
  const auto missing = run_memsnav("process '" + (d / "nonexistent.csv").string() + "' --out '" + (d / "p").string() + "'");
  EXPECT_EQ(missing.rc, 64) << missing.out;
}
