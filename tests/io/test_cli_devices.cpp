// The device sources through the CLI: `memsnav run` on an IIO device (a sysfs-laid-out tree) runs the
// whole test-bed flow; missing buses and devices exit 2 with the bus or device named.
#include <gtest/gtest.h>

#include "cli_run.hpp"
#include "iio_tree.hpp"

namespace memsnav {
namespace {

TEST(CliDevices, RunOnAnIioDeviceTree) {
  test::FakeIioTree t;
  // 2.5 V on every input (1250 counts of 2 mV); the gyro input rises by 20 mV for 100 scans.
  std::vector<std::pair<std::vector<int>, std::int64_t>> scans;
  for (int k = 0; k < 300; ++k) {
    const int g = 1250 + (k >= 150 && k < 250 ? 10 : 0);
    scans.push_back({{1250, 1250, g}, 1'000'000'000 + std::int64_t{k} * 10'000'000});
  }
  t.append({0, 1, 2}, scans);
  test::ScratchDir out("cli-devices");
  const auto r = test::run_memsnav("run --source 'iio:ads1015,channels=acc_x:voltage0,acc_y:voltage1,gyro_z:voltage2,"
                                   "rate=100,root=" + t.root() + "' --samples 150 --out '" + (out.path() / "run").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("(150 samples)"), std::string::npos) << r.out;
  // The gyro step (20 mV at 12.5 mV/deg/s over 1 s) turns the heading by about 1.6 deg.
  const auto h = r.out.rfind("heading = ");
  ASSERT_NE(h, std::string::npos);
  const double heading = std::stod(r.out.substr(h + 10));
  EXPECT_NEAR(std::abs(heading), 1.6, 0.2) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out.path() / "run" / "run.db"));  // the run store (docs/run.md)
  EXPECT_EQ(test::get(t.dev / "buffer/enable"), "0");  // the buffer is stopped at the end
}

TEST(CliDevices, MissingBusOrDeviceExitsTwoNamingIt) {
  const auto a = test::run_memsnav("run --source i2c:97:0x48 --samples 10");
  EXPECT_EQ(a.rc, 2);
  EXPECT_NE(a.out.find("/dev/i2c-97"), std::string::npos) << a.out;
  const auto b = test::run_memsnav("run --source iio:memsnav-no-such-device --samples 10");
  EXPECT_EQ(b.rc, 2);
  EXPECT_NE(b.out.find("iio:memsnav-no-such-device"), std::string::npos) << b.out;
  const auto c = test::run_memsnav("run --source i2c:1:0x10 --samples 10");
  EXPECT_EQ(c.rc, 2);
  EXPECT_NE(c.out.find("0x48..0x4b"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace memsnav
