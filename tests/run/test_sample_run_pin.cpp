// Pins `memsnav run` on the bundled recording to an independent computation: the expected figures in
// tests/run/data/sample-run-expected.txt come from tests/run/data/sample_run_expected.py, a plain-Python
// reading of the report's calibration and pipeline that shares no code with memsnav.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "scratch.hpp"

namespace {

std::map<std::string, double> expected() {
  std::ifstream in(std::string(MEMSNAV_SOURCE_DIR) + "/tests/run/data/sample-run-expected.txt");
  std::map<std::string, double> out;
  std::string key;
  double v = 0.0;
  while (in >> key >> v) out[key] = v;
  return out;
}

}  // namespace

TEST(SampleRunPin, FinalPositionMatchesIndependentComputation) {
  const auto want = expected();
  ASSERT_EQ(want.size(), 4U) << "tests/run/data/sample-run-expected.txt unreadable";
  const memsnav::test::ScratchDir dir("pin");
  const auto out = dir / "run";
  const auto r = memsnav::test::run_memsnav("run --json --out '" + out.string() + "' --source csv:'" +
                                            std::string(MEMSNAV_SOURCE_DIR) + "/data/sample-run.csv'",
                                            memsnav::test::Streams::stdout_only);
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto& res = j.at("result");
  // Different summation orders (Python vs C++) agree to rounding: 1e-9 m over a 4.5 m track.
  EXPECT_NEAR(res.at("x_m").get<double>(), want.at("x_m"), 1e-9);
  EXPECT_NEAR(res.at("y_m").get<double>(), want.at("y_m"), 1e-9);
  EXPECT_NEAR(res.at("heading_deg").get<double>(), want.at("heading_deg"), 1e-9);
  EXPECT_EQ(res.at("samples").get<int>(), static_cast<int>(want.at("samples")));
}
