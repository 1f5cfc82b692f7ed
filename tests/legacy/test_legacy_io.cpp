// Legacy folder writer/reader round trip, number formatting, cal.txt, xz input.
#include <gtest/gtest.h>

#include <charconv>
#include <cstdint>
#include <string>

#include "legacy_test_util.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/legacy_folder.hpp"

namespace {

namespace fs = std::filesystem;
using memsnav::io::LegacyFolderReader;
using memsnav::io::LegacyFolderWriter;
using memsnav::io::LegacySample;
using memsnav::test::read_text;
using memsnav::test::ScratchDir;
using memsnav::test::write_text;

std::string secs(std::int64_t ns) {
  char b[40];
  return std::string(b, memsnav::io::format_seconds(ns, b));
}

TEST(LegacyIo, FormatSecondsIsExact) {
  EXPECT_EQ(secs(0), "0");
  EXPECT_EQ(secs(165'000'000), "0.165");
  EXPECT_EQ(secs(1'000'000'001), "1.000000001");
  EXPECT_EQ(secs(-2'500'000'000), "-2.5");
  EXPECT_EQ(secs(INT64_MIN), "-9223372036.854775808");
}

TEST(LegacyIo, WriterReaderRoundTrip) {
  ScratchDir d("io_rt");
  const fs::path dir = d.path() / "rec";
  {
    LegacyFolderWriter w(dir);
    for (std::int64_t i = 0; i < 1000; ++i)
      w.push(i * 165'000'017 + 3, 500 + i % 20, 1023 - i % 7, i % 5);
    w.set_bias({2.5, 2.4875, 2.5125});
    EXPECT_FALSE(fs::exists(dir / "timing.txt"));  // nothing under the final name before close()
    w.close();
  }
  LegacyFolderReader r(dir);
  LegacySample s;
  std::int64_t i = 0;
  while (r.next(s)) {
    ASSERT_EQ(s.t_ns, i * 165'000'017 + 3);
    ASSERT_EQ(s.acc_x_counts, 500 + i % 20);
    ASSERT_EQ(s.acc_y_counts, 1023 - i % 7);
    ASSERT_EQ(s.gyro_counts, i % 5);
    ++i;
  }
  EXPECT_EQ(i, 1000);
  const auto b = memsnav::io::read_cal_file(dir / "cal.txt");
  EXPECT_EQ(b.acc_x_V, 2.5);
  EXPECT_EQ(b.acc_y_V, 2.4875);
  EXPECT_EQ(b.gyro_V, 2.5125);
}

TEST(LegacyIo, WriterRejectsBadSamplesAndCleansUp) {
  ScratchDir d("io_bad");
  {
    LegacyFolderWriter w(d.path(), 10);
    w.push(0, 1, 2, 3);
    EXPECT_THROW(w.push(0, 1, 2, 3), std::invalid_argument);  // time must increase
    EXPECT_THROW(w.push(1, 1024, 2, 3), std::invalid_argument);
    EXPECT_THROW(w.push(1, 1, -1, 3), std::invalid_argument);
  }  // destroyed without close(): no files, no temporaries
  EXPECT_TRUE(fs::is_empty(d.path()));
}

TEST(LegacyIo, WriterClearsStaleResultsOfAnotherRecording) {
  ScratchDir d("io_stale");
  write_text(d.path() / "xposition.txt", "1\n");
  write_text(d.path() / "cal.txt", "2.5\n2.5\n2.5\n");
  LegacyFolderWriter w(d.path());
  w.push(0, 1, 2, 3);
  w.push(1, 1, 2, 3);
  w.close();
  EXPECT_FALSE(fs::exists(d.path() / "xposition.txt"));
  EXPECT_FALSE(fs::exists(d.path() / "cal.txt"));  // no set_bias(): the old one belonged to another recording
  EXPECT_EQ(read_text(d.path() / "timing.txt"), "0\n0.000000001\n");
}

TEST(LegacyIo, ReaderAcceptsDecimalFormsAndCrLf) {
  ScratchDir d("io_forms");
  write_text(d.path() / "timing.txt", "1e-3\r\n+0.002\r\n 0.0030 \r\n");
  write_text(d.path() / "accelx.txt", "512.0\n+7\n 0 \n");
  write_text(d.path() / "accely.txt", "1\n2\n3");  // no final newline
  write_text(d.path() / "gyro.txt", "1023\n1e2\n0\n");
  LegacyFolderReader r(d.path());
  LegacySample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.t_ns, 1'000'000);
  EXPECT_EQ(s.acc_x_counts, 512);
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.t_ns, 2'000'000);
  EXPECT_EQ(s.acc_x_counts, 7);
  EXPECT_EQ(s.gyro_counts, 100);
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.t_ns, 3'000'000);
  EXPECT_EQ(s.acc_y_counts, 3);
  EXPECT_FALSE(r.next(s));
  EXPECT_EQ(r.samples(), 3u);
}

TEST(LegacyIo, CalFileBlankLines) {
  ScratchDir d("io_cal");
  write_text(d.path() / "cal.txt", "2.5\n2.5\n2.5\n\n\n");  // trailing blank lines are fine
  EXPECT_EQ(memsnav::io::read_cal_file(d.path() / "cal.txt").gyro_V, 2.5);
  write_text(d.path() / "cal.txt", "2.5\n\n2.5\n2.5\n");
  try {
    memsnav::io::read_cal_file(d.path() / "cal.txt");
    FAIL();
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.field(), "acc_y_bias_V");
  }
}

}  // namespace
