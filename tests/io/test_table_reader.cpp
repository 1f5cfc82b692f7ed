#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/table_reader.hpp"
#include "scratch.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {
fs::path write_tmp(const std::string& name, const std::string& content) {
  static const memsnav::test::ScratchDir d("table-reader");
  const auto p = d / name;
  std::ofstream(p) << content;
  return p;
}
}  // namespace

TEST(TableReader, CsvWithMetadataAndHeader) {
  const auto p = write_tmp("t1.csv", "# profile: testbed-2007\n# rate_hz: 6.06\nt_s,acc_x_counts\n0.0,512\n0.165,513\n");
  io::TableReader r(p);
  EXPECT_EQ(r.meta("profile"), "testbed-2007");
  ASSERT_EQ(r.columns().size(), 2U);
  EXPECT_EQ(r.require_column("acc_x_counts"), 1U);
  std::vector<double> row;
  ASSERT_TRUE(r.next(row));
  EXPECT_DOUBLE_EQ(row[1], 512);
  ASSERT_TRUE(r.next(row));
  EXPECT_DOUBLE_EQ(row[0], 0.165);
  EXPECT_EQ(r.line_number(), 5U);
  EXPECT_FALSE(r.next(row));
}

TEST(TableReader, WhitespaceNoHeader) {
  const auto p = write_tmp("t2.txt", "0.03 32768 32770 1\n0.04 32769 32771 2\n");
  io::TableReader r(p);
  EXPECT_FALSE(r.has_header());
  EXPECT_EQ(r.columns().size(), 4U);
  std::vector<double> row;
  ASSERT_TRUE(r.next(row));
  EXPECT_DOUBLE_EQ(row[2], 32770);
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(r.line_number(), 2U);
}

TEST(TableReader, BadNumberNamesLineAndColumn) {
  const auto p = write_tmp("t3.csv", "t_s,gyro_z_dps\n0,1\n1,abc\n");
  io::TableReader r(p);
  std::vector<double> row;
  ASSERT_TRUE(r.next(row));
  try {
    r.next(row);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3U);
    EXPECT_EQ(e.field(), "gyro_z_dps");
  }
}

TEST(TableReader, NanRejectedByDefault) {
  const auto p = write_tmp("t4.csv", "a,b\n1,nan\n");
  io::TableReader r(p);
  std::vector<double> row;
  EXPECT_THROW(r.next(row), InputError);
}

TEST(TableReader, WrongFieldCount) {
  const auto p = write_tmp("t5.csv", "a,b\n1,2,3\n");
  io::TableReader r(p);
  std::vector<double> row;
  EXPECT_THROW(r.next(row), InputError);
}

TEST(TableReader, EmptyFile) {
  const auto p = write_tmp("t6.csv", "");
  EXPECT_THROW(io::TableReader r(p), InputError);
}

TEST(TableReader, ReadsSharedXzCsv) {
  const fs::path p = fs::path(MEMSNAV_SHARED_DATA_DIR) / "adis16405-static/adis_16405_imu2.csv.xz";
  ASSERT_TRUE(fs::exists(p)) << p;
  io::TableReader r(p);
  ASSERT_TRUE(r.column_index("gyro_z_dps").has_value());
  std::vector<double> row;
  std::size_t n = 0;
  double sum_az = 0;
  while (n < 1000 && r.next(row)) {
    sum_az += row[r.require_column("acc_z_g")];
    ++n;
  }
  EXPECT_EQ(n, 1000U);
  EXPECT_NEAR(sum_az / 1000.0, -1.016, 0.01);  // SOURCE.txt: z accel mean about -1.016 g
}
