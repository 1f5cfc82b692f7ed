// RecordingSink: the CSV and legacy sinks write what the sources read back; abort leaves nothing.
#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/legacy.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/io/sources.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
Layout counts3() {
  return Layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
}
void write_some(io::RecordingSink& s, int n) {
  s.open(counts3(), RecordingInfo{"testbed-2007", 6.06, "test", {}, "", 0, ""});
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.t_ns = i * 165'000'000LL;
    f.value[0] = 500 + i;
    f.value[1] = 510;
    f.value[2] = 512 - i;
    s.write(f);
  }
}
}  // namespace

TEST(RecordingSink, CsvAndLegacyRoundTripThroughOpenSource) {
  const auto dir = memsnav::test::io_tmp_dir() / "sinks";
  fs::remove_all(dir);
  fs::create_directories(dir);  // the CSV writer writes into an existing folder; the legacy one creates its own
  for (const std::string& spec : std::vector<std::string>{"csv:" + (dir / "a.csv").string(), (dir / "b.csv").string(),
                                 "legacy:" + (dir / "leg1").string(), (dir / "leg2").string()}) {
    io::SinkOptions so;
    so.adc_bits = 10;
    auto sink = io::make_sink(spec, so);
    write_some(*sink, 5);
    EXPECT_EQ(sink->frames(), 5U);
    sink->close();
    auto src = io::open_source(sink->path().string());
    Frame f;
    int n = 0;
    while (src->next(f)) {
      EXPECT_EQ(f.t_ns, n * 165'000'000LL) << spec;
      EXPECT_DOUBLE_EQ(f.value[0], 500 + n) << spec;
      EXPECT_DOUBLE_EQ(f.value[2], 512 - n) << spec;
      ++n;
    }
    EXPECT_EQ(n, 5) << spec;
  }
}

TEST(RecordingSink, AbortAndDestructionLeaveNothing) {
  const auto dir = memsnav::test::io_tmp_dir() / "sinks_abort";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    auto sink = io::make_sink((dir / "x.csv").string());
    write_some(*sink, 3);
    sink->abort();
  }
  {
    auto sink = io::make_sink("legacy:" + (dir / "leg").string());
    write_some(*sink, 3);
  }  // destroyed without close()
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
  EXPECT_FALSE(fs::exists(dir / "leg" / "timing.txt"));
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_TRUE(e.is_directory()) << "left behind: " << e.path();
}

TEST(RecordingSink, LegacyNeedsTheThreeCountChannels) {
  io::LegacyFolderSink s(memsnav::test::io_tmp_dir() / "leg_bad");
  EXPECT_THROW(s.open(Layout{{{"acc_x_g", Unit::g}}}, RecordingInfo{}), std::invalid_argument);
}
