// The one reading path: every scheme through open_source, the built-in registration without a process,
// poll/stats/seq/position, and every real data format in ../shared/data that is IMU text.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "expect_error.hpp"
#include "io_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/imu_tk.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/sources.hpp"

using namespace memsnav;
using memsnav::test::kShared;
using memsnav::test::kSourceDir;
using memsnav::test::write_file;

namespace {
using memsnav::test::catch_input;
std::size_t count_frames(Source& s) {
  Frame f;
  std::size_t n = 0;
  while (s.next(f)) ++n;
  return n;
}
}  // namespace

TEST(SourceRegistry, BuiltinsRegisterOnceFromAnyThread) {
  std::vector<std::thread> ts;
  for (int i = 0; i < 4; ++i) ts.emplace_back([] { io::register_builtin_sources(); });
  for (auto& t : ts) t.join();
  io::register_builtin_sources();
  const auto s = io::source_schemes();
  for (const char* want : {"csv", "imu_tk", "legacy", "mpu6050", "sim"})
    EXPECT_NE(std::find(s.begin(), s.end(), want), s.end()) << want;
  const auto e = catch_input([] { io::open_source("nosuch:thing"); });
  EXPECT_NE(e.message().find("unknown source scheme 'nosuch:'"), std::string::npos);
  EXPECT_NE(e.message().find("imu_tk:"), std::string::npos);
}

TEST(SourceRegistry, UserSchemeIsKept) {
  io::register_source_scheme("fixed-test", [](const std::string&, const io::SourceOptions& o) {
    return io::open_source("sim:stationary,duration_s=1", o);
  });
  auto s = io::open_source("fixed-test:x");
  EXPECT_GT(count_frames(*s), 0U);
  EXPECT_THROW(io::register_source_scheme("X", nullptr), std::invalid_argument);
}

TEST(SimScheme, OpensWithoutAProcessAndNumbersFrames) {
  io::SourceOptions o;
  o.seed = 7;
  auto s = io::open_source("sim:stationary,duration_s=2", o);
  EXPECT_EQ(s->layout().channels.at(0).name, "acc_x_counts");
  Frame f;
  std::uint64_t n = 0;
  while (true) {
    const PollStatus st = s->poll(f, std::chrono::milliseconds(10));
    if (st == PollStatus::end) break;
    ASSERT_EQ(st, PollStatus::frame);
    EXPECT_EQ(f.seq, n);
    ++n;
  }
  EXPECT_GT(n, 5U);
  EXPECT_EQ(s->stats().frames, n);
  EXPECT_EQ(s->stats().dropped_frames, 0U);
  EXPECT_EQ(s->poll(f, std::chrono::milliseconds(1)), PollStatus::end);
  const auto e = catch_input([] { io::open_source("sim:stationary,colour=red"); });
  EXPECT_EQ(e.field(), "colour");
  EXPECT_EQ(e.file(), "sim:stationary,colour=red");
}

TEST(CsvScheme, BundledRecordingWithPositionAndSeq) {
  auto s = io::open_source((kSourceDir / "data" / "sample-run.csv").string());
  EXPECT_EQ(s->info().profile, "testbed-2007");
  EXPECT_EQ(s->info().profile_line, 2U);
  Frame f;
  ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.seq, 0U);
  EXPECT_EQ(s->position().line, 8U);  // 6 metadata lines, header at 7
  EXPECT_NE(s->position().file.find("sample-run.csv"), std::string::npos);
  ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.seq, 1U);
  EXPECT_EQ(f.t_ns, 165'000'000);
  ASSERT_NE(s->time_axis(), nullptr);
  EXPECT_EQ(s->time_axis()->field(), "t_s");
}

TEST(CsvScheme, GenericTableWithoutTimeNeedsARate) {
  const auto p = write_file("onecol.txt", "# a comment\n1.5\n2.5\n3.5\n");
  const auto e = catch_input([&] { io::open_source(p.string()); });
  EXPECT_EQ(e.field(), "t_s");
  EXPECT_NE(e.message().find("no sample rate"), std::string::npos) << e.what();
  io::SourceOptions o;
  o.table_rate_hz = 4.0;
  auto s = io::open_source("csv:" + p.string(), o);
  EXPECT_EQ(s->layout().channels.at(0).unit, Unit::unitless);
  Frame f;
  ASSERT_TRUE(s->next(f));
  ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.t_ns, 250'000'000);
  EXPECT_DOUBLE_EQ(f.value[0], 2.5);
  EXPECT_EQ(s->position().line, 3U);
}

TEST(CsvScheme, ColumnUnitMappingAndRequestedTimeColumn) {
  const auto p = write_file("mapped.csv", "tick,gx,ax\n0,1,0.5\n10,2,0.25\n20,3,0.125\n");
  io::SourceOptions o;
  o.time_column = "tick";
  o.column_units = "tick=ms,gx=dps,*=g";
  auto s = io::open_source(p.string(), o);
  ASSERT_EQ(s->layout().size(), 2U);
  EXPECT_EQ(s->layout().channels[0].unit, Unit::dps);
  EXPECT_EQ(s->layout().channels[1].unit, Unit::g);
  Frame f;
  ASSERT_TRUE(s->next(f));
  ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.t_ns, 10'000'000);
  o.column_units = "gx=furlongs";
  const auto e = catch_input([&] { io::open_source(p.string(), o); });
  EXPECT_EQ(e.field(), "column_units");
  o.column_units = "";
  o.time_column = "clock";
  const auto e2 = catch_input([&] { io::open_source(p.string(), o); });
  EXPECT_NE(e2.message().find("tick"), std::string::npos) << e2.what();  // lists the columns
}

TEST(CsvScheme, DirectoryWhereAFileIsExpected) {
  const auto e = catch_input([] { io::open_source("csv:" + memsnav::test::io_tmp_dir().string()); });
  EXPECT_NE(e.message().find("is a directory"), std::string::npos) << e.what();
}

TEST(CsvScheme, ByteOrderMarkIsSkipped) {
  const auto p = write_file("bom.csv", "\xEF\xBB\xBFt_s,acc_x_g\n0,1\n0.01,1\n");
  auto s = io::open_source(p.string());
  EXPECT_EQ(s->layout().channels.at(0).name, "acc_x_g");
  EXPECT_EQ(count_frames(*s), 2U);
}

TEST(RealData, Mpu6050AutoDetectedAndExplicit) {
  const auto p = kShared / "mpu6050-set2" / "unmoved-with-x-pointing-forward" / "mpu6050.csv";
  for (const std::string& spec : std::vector<std::string>{p.string(), "mpu6050:" + p.string()}) {
    auto s = io::open_source(spec);
    ASSERT_EQ(s->layout().size(), 7U);
    EXPECT_EQ(s->layout().channels[0].unit, Unit::g);
    EXPECT_EQ(s->layout().channels[3].unit, Unit::dps);
    EXPECT_EQ(s->layout().channels[6].unit, Unit::degC);
    EXPECT_GT(count_frames(*s), 10000U);
    EXPECT_TRUE(s->time_axis()->bursty());
  }
  const auto e = catch_input([&] {
    io::open_source("mpu6050:" + (kShared / "mpu6050-set2" / "unmoved-with-x-pointing-forward" / "hmc5883l.csv").string());
  });
  EXPECT_NE(e.message().find("not an MPU6050 file"), std::string::npos);
}

TEST(RealData, MagnetometerTableReadsUnitless) {
  auto s = io::open_source((kShared / "mpu6050-set2" / "full-sphere" / "hmc5883l.csv").string());
  EXPECT_EQ(s->layout().channels.at(0).name, "mag_x");
  EXPECT_EQ(s->layout().channels.at(0).unit, Unit::unitless);
  EXPECT_GT(count_frames(*s), 1000U);
}

TEST(RealData, ImuTkPair) {
  const auto d = kShared / "imu_tk-xsens";
  auto s = io::open_source("imu_tk:" + (d / "xsens_acc.mat").string() + "," + (d / "xsens_gyro.mat").string());
  ASSERT_EQ(s->layout().size(), 6U);
  EXPECT_EQ(s->layout().channels[3].name, "gyro_x_counts");
  Frame f;
  ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.t_ns, 29'840'000);
  EXPECT_DOUBLE_EQ(f.value[0], 33108);
  EXPECT_DOUBLE_EQ(f.value[3], 32786);
  std::size_t n = 1;
  while (s->next(f)) ++n;
  EXPECT_EQ(n, 51175U);
  const auto e = catch_input([] { io::open_source("imu_tk:"); });
  EXPECT_NE(e.message().find("nothing after"), std::string::npos);
}

TEST(RealData, ImuTkPairWithMismatchedTimesIsRefused) {
  const auto a = write_file("acc.mat", "0.01 1 2 3\n0.02 1 2 3\n");
  const auto g = write_file("gyro.mat", "0.01 1 2 3\n0.03 1 2 3\n");
  const auto e = catch_input([&] {
    auto s = io::open_source("imu_tk:" + a.string() + "," + g.string());
    Frame f;
    while (s->next(f)) {
    }
  });
  EXPECT_EQ(e.line(), 2U);
  EXPECT_NE(e.message().find("differs"), std::string::npos);
}

TEST(RealData, AdisXzWithoutTimeColumnAtAGivenRate) {
  io::SourceOptions o;
  o.table_rate_hz = 100.0;
  auto s = io::open_source((kShared / "adis16405-static" / "adis_16405_imu2.csv.xz").string(), o);
  ASSERT_EQ(s->layout().size(), 6U);
  EXPECT_EQ(s->layout().channels[0].unit, Unit::dps);
  Frame f;
  for (int i = 0; i < 101; ++i) ASSERT_TRUE(s->next(f));
  EXPECT_EQ(f.t_ns, 1'000'000'000);
  EXPECT_EQ(s->info().time_source, "rate 100 Hz given");
}

TEST(RealData, AllanReferenceOneNumberPerLine) {
  io::SourceOptions o;
  o.table_rate_hz = 1.0;
  for (const char* f : {"nbs14/nbs14_10_frequency.txt", "phasedat/PHASE.DAT"}) {
    auto s = io::open_source((kShared / "allan-reference" / f).string(), o);
    EXPECT_EQ(s->layout().size(), 1U);
    EXPECT_GT(count_frames(*s), 8U) << f;
  }
}

TEST(RealData, XioDuplicatesRefusedByDefaultKeptOnRequest) {
  // As a generic table (csv:); the bare path is the xio format (test_nav_formats.cpp).
  const auto p = "csv:" + (kShared / "xio-ngimu-loop" / "short_walk.csv").string();
  const auto e = catch_input([&] {
    auto s = io::open_source(p);
    count_frames(*s);
  });
  EXPECT_EQ(e.field(), "Time (s)");
  EXPECT_NE(e.message().find("duplicate timestamp"), std::string::npos);
  io::SourceOptions o;
  o.time.duplicates = TimeAxisOptions::Duplicates::keep;
  auto s = io::open_source(p, o);
  EXPECT_EQ(s->layout().channels.at(0).unit, Unit::dps);
  EXPECT_EQ(s->layout().channels.at(3).unit, Unit::g);
  EXPECT_EQ(count_frames(*s), 16539U);
  EXPECT_GT(s->time_axis()->duplicates(), 100U);
}

TEST(RealData, RtkRawLogWithSkippedFirstLineAndTickInMs) {
  // The logger's first and last lines are truncated: the first is skipped, the last is named plainly.
  io::SourceOptions o;
  o.skip_rows = 1;
  o.header = false;
  o.time_column = "c6";
  o.column_units = "c6=ms,c0=g,c1=g,c2=g,c3=dps,c4=dps,c5=dps";
  auto s = io::open_source((kShared / "rtk-imu-walk" / "imu_1730.csv").string(), o);
  ASSERT_EQ(s->layout().size(), 6U);
  EXPECT_EQ(s->layout().channels[0].unit, Unit::g);
  std::size_t n = 0;
  Frame f, last;
  const auto e = catch_input([&] {
    while (s->next(f)) {
      ++n;
      last = f;
    }
  });
  EXPECT_EQ(n, 20455U);
  EXPECT_EQ(e.line(), 20457U);
  EXPECT_NEAR(ns_to_seconds(last.t_ns - 3326345 * 1'000'000LL), 134.25, 0.1);  // tick in ms, first row 3326345
}
