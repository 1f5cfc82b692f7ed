// CSV recording format: writer/reader round trip, xz, and every bad-input case naming file/line/field.
#include <gtest/gtest.h>
#include <lzma.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/csv_recording.hpp"
#include "scratch.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {

fs::path tmp_dir() {
  static const memsnav::test::ScratchDir d("run-csv");
  return d.path();
}

fs::path write(const std::string& name, const std::string& text) {
  const auto p = tmp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

const char* kHead = "# memsnav-recording: 1\n# profile: testbed-2007\n# rate_hz: 6.06\n# device: bench\n# adc_bits: 10\n";

// Expect an InputError from opening and draining the file, with this line and field.
void expect_error(const std::string& name, const std::string& text, std::size_t line, const std::string& field,
                  const std::string& words) {
  const auto p = write(name, text);
  try {
    io::CsvRecordingSource src(p);
    Frame f;
    while (src.next(f)) {
    }
    FAIL() << name << ": expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string()) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(CsvRecording, ReadsMetadataLayoutAndRows) {
  const auto p = write("ok.csv", std::string(kHead) + "# operator: jd\nt_s,acc_x_counts,acc_y_counts,gyro_z_counts,supply_V\n"
                                                     "0,512,511,510,5.01\n0.165,1023,0,512,4.99\n");
  io::CsvRecordingSource src(p);
  EXPECT_EQ(src.info().profile, "testbed-2007");
  EXPECT_DOUBLE_EQ(src.info().rate_hz, 6.06);
  EXPECT_EQ(src.info().device, "bench");
  ASSERT_EQ(src.adc_bits(), 10);
  bool has_operator = false;
  for (const auto& [k, v] : src.info().extra) has_operator |= (k == "operator" && v == "jd");
  EXPECT_TRUE(has_operator);
  ASSERT_EQ(src.layout().size(), 4U);
  EXPECT_EQ(src.layout().channels[3].name, "supply_V");
  EXPECT_EQ(src.layout().channels[3].unit, Unit::V);
  EXPECT_EQ(src.layout().channels[0].unit, Unit::counts);
  Frame f;
  ASSERT_TRUE(src.next(f));
  EXPECT_EQ(f.t_ns, 0);
  EXPECT_DOUBLE_EQ(f.value[0], 512);
  EXPECT_DOUBLE_EQ(f.value[3], 5.01);
  EXPECT_EQ(f.saturated, 0U);
  ASSERT_TRUE(src.next(f));
  EXPECT_EQ(f.t_ns, 165'000'000);
  EXPECT_TRUE(f.is_saturated(0));   // 1023 = full scale
  EXPECT_TRUE(f.is_saturated(1));   // 0
  EXPECT_FALSE(f.is_saturated(2));
  EXPECT_FALSE(src.next(f));
  EXPECT_EQ(src.rows(), 2U);
}

TEST(CsvRecording, WriterReaderRoundTripIsExact) {
  Layout l;
  l.channels = {{"acc_x_counts", Unit::counts}, {"gyro_z_dps", Unit::dps}, {"temp_degC", Unit::degC}};
  RecordingInfo info;
  info.profile = "testbed-2007";
  info.rate_hz = 1.0 / 0.165;
  info.device = "sim:stationary";
  info.extra = {{"seed", "42"}};
  const auto p = tmp_dir() / "rt.csv";
  fs::remove(p);
  {
    io::CsvRecordingWriter w(p, l, info, 10);
    for (int i = 0; i < 100; ++i) {
      Frame f;
      f.t_ns = 1'000'000'007LL * i + 3;  // odd nanoseconds survive
      f.value[0] = 500 + i;
      f.value[1] = 0.1 * i - 3.3333333333333335;
      f.value[2] = 25.0 + 1e-9 * i;
      w.write(f);
    }
    EXPECT_FALSE(fs::exists(p));  // atomic: nothing under the final name before close()
    w.close();
  }
  io::CsvRecordingSource src(p);
  EXPECT_EQ(src.info().profile, "testbed-2007");
  EXPECT_DOUBLE_EQ(src.info().rate_hz, 1.0 / 0.165);
  EXPECT_EQ(src.info().device, "sim:stationary");
  EXPECT_EQ(src.adc_bits(), 10);
  ASSERT_EQ(src.layout().size(), 3U);
  EXPECT_EQ(src.layout().channels[1].unit, Unit::dps);
  Frame f;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(src.next(f));
    EXPECT_EQ(f.t_ns, 1'000'000'007LL * i + 3);
    EXPECT_EQ(f.value[0], 500 + i);
    EXPECT_EQ(f.value[1], 0.1 * i - 3.3333333333333335);  // bit-exact
    EXPECT_EQ(f.value[2], 25.0 + 1e-9 * i);
  }
  EXPECT_FALSE(src.next(f));
}

TEST(CsvRecording, WriterLeavesNothingWithoutCloseAndRejectsBadRows) {
  Layout l;
  l.channels = {{"acc_x_counts", Unit::counts}};
  const auto p = tmp_dir() / "never.csv";
  fs::remove(p);
  {
    io::CsvRecordingWriter w(p, l, RecordingInfo{}, 10);
    Frame f;
    f.t_ns = 10;
    f.value[0] = 3;
    w.write(f);
    EXPECT_THROW(w.write(f), std::invalid_argument);  // same time
    f.t_ns = 20;
    f.value[0] = 1024;
    EXPECT_THROW(w.write(f), std::invalid_argument);  // beyond 10 bits
    f.value[0] = 2.5;
    EXPECT_THROW(w.write(f), std::invalid_argument);  // not an integer count
    f.value[0] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(w.write(f), std::invalid_argument);
  }
  EXPECT_FALSE(fs::exists(p));
  for (const auto& e : fs::directory_iterator(tmp_dir()))
    EXPECT_EQ(e.path().filename().string().find("never.csv.tmp"), std::string::npos) << e.path();
  Layout bad;
  bad.channels = {{"acc_x", Unit::counts}};
  EXPECT_THROW(io::CsvRecordingWriter(tmp_dir() / "bad.csv", bad, RecordingInfo{}), std::invalid_argument);
}

TEST(CsvRecording, ReadsXzCompressed) {
  const std::string text = std::string(kHead) + "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n0,1,2,3\n1,4,5,6\n";
  std::string out(text.size() + 1024, '\0');
  std::size_t pos = 0;
  ASSERT_EQ(lzma_easy_buffer_encode(6, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const uint8_t*>(text.data()),
                                    text.size(), reinterpret_cast<uint8_t*>(out.data()), &pos, out.size()),
            LZMA_OK);
  out.resize(pos);
  const auto p = write("rec.csv.xz", out);
  io::CsvRecordingSource src(p);
  Frame f;
  ASSERT_TRUE(src.next(f));
  ASSERT_TRUE(src.next(f));
  EXPECT_EQ(f.t_ns, 1'000'000'000);
  EXPECT_DOUBLE_EQ(f.value[2], 6);
  EXPECT_FALSE(src.next(f));
}

TEST(CsvRecordingErrors, EveryDefectNamesFileLineField) {
  const std::string h = std::string(kHead);  // 5 metadata lines; header is line 6, first row line 7
  expect_error("not.csv", h + "time,acc_x_counts\n0,1\n", 6, "time", "no unit suffix");
  expect_error("not2.csv", h + "acc_x_counts,acc_y_counts\n1,2\n", 6, "t_s", "no t_s column");
  expect_error("nosuffix.csv", h + "t_s,acc_x_counts,gyro\n0,1,2\n", 6, "gyro", "no unit suffix");
  expect_error("badsuffix.csv", h + "t_s,acc_x_furlongs\n0,1\n", 6, "acc_x_furlongs", "no unit suffix");
  expect_error("dupcol.csv", h + "t_s,acc_x_counts,acc_x_counts\n0,1,2\n", 6, "acc_x_counts", "duplicate column");
  expect_error("dup.csv", h + "t_s,acc_x_counts\n0,1\n0.165,2\n0.165,3\n", 9, "t_s", "duplicate timestamp");
  expect_error("back.csv", h + "t_s,acc_x_counts\n0,1\n0.33,2\n0.165,3\n", 9, "t_s", "backwards");
  expect_error("nan.csv", h + "t_s,acc_x_counts,supply_V\n0,1,nan\n", 7, "supply_V", "not finite");
  expect_error("inf.csv", h + "t_s,acc_x_counts\ninf,1\n", 7, "t_s", "not finite");
  expect_error("garbage.csv", h + "t_s,acc_x_counts\n0,12x\n", 7, "acc_x_counts", "not a number");
  expect_error("frac.csv", h + "t_s,acc_x_counts\n0,511.5\n", 7, "acc_x_counts", "integers");
  expect_error("range.csv", h + "t_s,acc_x_counts\n0,1024\n", 7, "acc_x_counts", "outside 0..1023");
  expect_error("neg.csv", h + "t_s,acc_x_counts\n0,-1\n", 7, "acc_x_counts", "outside 0..1023");
  expect_error("short.csv", h + "t_s,acc_x_counts,acc_y_counts\n0,1\n", 7, "", "expected 3 fields");
  expect_error("version.csv", "# memsnav-recording: 2\nt_s,acc_x_counts\n0,1\n", 0, "memsnav-recording", "not supported");
  expect_error("rate.csv", "# rate_hz: fast\nt_s,acc_x_counts\n0,1\n", 0, "rate_hz", "not a number");
  expect_error("rate0.csv", "# rate_hz: 0\nt_s,acc_x_counts\n0,1\n", 0, "rate_hz", "> 0");
  expect_error("bits.csv", "# adc_bits: 40\nt_s,acc_x_counts\n0,1\n", 0, "adc_bits", "1..31");
  expect_error("empty.csv", "# memsnav-recording: 1\n", 0, "", "empty file");
  expect_error("onlyt.csv", "t_s\n0\n", 1, "", "no channel columns");
}

TEST(CsvRecordingErrors, CountsRangeNeedsBitsFromFileOrOptions) {
  // Without adc_bits anywhere only integrality is checked.
  const auto p = write("nobits.csv", "t_s,acc_x_counts\n0,4095\n");
  {
    io::CsvRecordingSource src(p);
    Frame f;
    EXPECT_TRUE(src.next(f));
  }
  io::CsvRecordingOptions o;
  o.adc_bits = 10;
  io::CsvRecordingSource src(p, o);
  Frame f;
  try {
    src.next(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2U);
    EXPECT_EQ(e.field(), "acc_x_counts");
  }
  // File and caller disagree on the ADC: an error, not a silent choice.
  const auto q = write("bits12.csv", "# adc_bits: 12\nt_s,acc_x_counts\n0,4095\n");
  try {
    io::CsvRecordingSource s2(q, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "adc_bits");
    EXPECT_NE(std::string(e.what()).find("12 bits"), std::string::npos);
  }
}
