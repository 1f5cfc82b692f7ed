// Issue-12 defects of the one reader, where the user meets them (memsnav run): exit 2, file:line: field.
#include <gtest/gtest.h>

#include "cli_run.hpp"
#include "io_test_util.hpp"

using memsnav::test::run_memsnav;
using memsnav::test::write_file;

namespace {
std::string run_on(const std::string& name, const std::string& content, int& rc) {
  const auto p = write_file(name, content);
  const auto out = memsnav::test::io_tmp_dir() / ("out_" + name);
  const auto r = run_memsnav("run --source '" + p.string() + "' --out '" + out.string() + "'");
  rc = r.rc;
  return r.out;
}
const char* kHeader = "t_s,acc_x_counts,acc_y_counts,gyro_z_counts\n";
}  // namespace

TEST(CliBadRecording, UnknownProfileIsRefusedNamingFileAndLine) {
  int rc = 0;
  const auto out = run_on("prof.csv", std::string("# memsnav-recording: 1\n# rate_hz: 6\n# profile: no-such-bed\n") +
                                          kHeader + "0,512,512,512\n",
                          rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("prof.csv:3: field 'profile': unknown profile 'no-such-bed'"), std::string::npos) << out;
}

TEST(CliBadRecording, HugeOrNanTimeIsAFileLineFieldError) {
  int rc = 0;
  auto out = run_on("huge_t.csv", std::string(kHeader) + "0,512,512,512\n1e12,512,512,512\n", rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("huge_t.csv:3: field 't_s'"), std::string::npos) << out;
  EXPECT_EQ(out.find("time is not finite"), std::string::npos) << out;
  out = run_on("nan_t.csv", std::string(kHeader) + "0,512,512,512\nnan,512,512,512\n", rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("nan_t.csv:3: field 't_s'"), std::string::npos) << out;
}

TEST(CliBadRecording, HeaderOnlyOrChannelLessIsBlamedOnTheFile) {
  int rc = 0;
  auto out = run_on("header_only.csv", std::string("# device: my-logger\n") + kHeader, rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("header_only.csv: no data rows"), std::string::npos) << out;
  EXPECT_EQ(out.find("my-logger"), std::string::npos) << out;
  out = run_on("no_channels.csv", "# device: my-logger\nt_s\n0\n0.1\n", rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("no_channels.csv:2: no channel columns"), std::string::npos) << out;
  EXPECT_EQ(out.find("my-logger"), std::string::npos) << out;
}
