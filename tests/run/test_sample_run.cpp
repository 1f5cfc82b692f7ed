// The bundled recording data/sample-run.csv is exactly what the documented generator produces.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "memsnav/io/csv_recording.hpp"
#include "sample_run_gen.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {
using memsnav::test::sample_run_csv;
}  // namespace

TEST(SampleRun, BundledFileMatchesGenerator) {
  const std::string text = memsnav::testing::generate_sample_run_csv();
  if (const char* r = std::getenv("MEMSNAV_REGENERATE_SAMPLE_RUN"); r && std::string(r) == "1") {
    fs::create_directories(sample_run_csv().parent_path());
    std::ofstream(sample_run_csv(), std::ios::binary) << text;
  }
  std::ifstream in(sample_run_csv(), std::ios::binary);
  ASSERT_TRUE(in) << sample_run_csv() << " missing; regenerate with MEMSNAV_REGENERATE_SAMPLE_RUN=1";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), text) << "data/sample-run.csv differs from tests/run/sample_run_gen.hpp";
}

TEST(SampleRun, ReadsBackAsAValidRecording) {
  memsnav::io::CsvRecordingSource src(sample_run_csv());
  EXPECT_EQ(src.info().profile, "testbed-2007");
  EXPECT_EQ(src.adc_bits(), 10);
  ASSERT_EQ(src.layout().size(), 3U);
  memsnav::Frame f;
  std::size_t n = 0;
  while (src.next(f)) ++n;
  // 100 calibration points + 18 still + 102 of motion and pauses (phase durations / 0.165 s, rounded).
  EXPECT_EQ(n, 220U);
}
