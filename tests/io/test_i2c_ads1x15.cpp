// The ADS1115/ADS1015 driver against an in-process fake device (a register model that checks every
// config word the driver writes and returns programmed conversions), bus failures (no acknowledge,
// EIO, the adapter vanishing), spec errors, and the Linux bus's errors for a bus that is not there.
#include <gtest/gtest.h>

#include <cerrno>
#include <array>
#include <thread>

#include "expect_error.hpp"
#include "io_test_util.hpp"
#include "memsnav/io/ads1x15.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {
namespace {

using namespace std::chrono_literals;

struct FakeAdsState {
  std::uint8_t address = 0x48;
  Ads1x15Model model = Ads1x15Model::ads1115;
  std::uint16_t config = 0x8583;          // power-on value
  std::array<std::int16_t, 4> volts_counts{};  // conversion register per AIN (ADS1015: already << 4)
  std::uint16_t conversion = 0;
  int busy_reads_per_conversion = 2;      // config reads with OS = 0 after a start
  int busy_left = 0;
  std::vector<std::uint16_t> started;     // config words that started a conversion
  std::string protocol_error;             // first protocol violation seen by the fake
  int fail_after = -1;                    // transfers until `fail_errno` (-1: never)
  int fail_errno = EIO;
  int transfers = 0;
};

class FakeAds final : public I2cBus {
 public:
  explicit FakeAds(FakeAdsState& s) : s_(s) {}
  std::string name() const override { return "/dev/i2c-fake"; }
  void write_register(std::uint8_t addr, std::uint8_t reg, std::span<const std::uint8_t> data) override {
    transfer(addr);
    if (reg != ads1x15::kConfigRegister || data.size() != 2) {
      note("write to register " + std::to_string(reg) + " of " + std::to_string(data.size()) + " bytes");
      return;
    }
    const auto cfg = static_cast<std::uint16_t>(data[0] << 8 | data[1]);
    if (!(cfg & ads1x15::kConfigOs)) note("single-shot config without OS");
    if (!(cfg & ads1x15::kConfigSingleShot)) note("continuous mode");
    if ((cfg & 3) != 3) note("comparator not disabled");
    const int mux = cfg >> 12 & 7;
    if (mux < 4) note("differential MUX");
    s_.config = static_cast<std::uint16_t>(cfg & ~ads1x15::kConfigOs);  // OS reads 0 while converting
    s_.conversion = static_cast<std::uint16_t>(s_.volts_counts[static_cast<std::size_t>(mux - 4)]);
    s_.busy_left = s_.busy_reads_per_conversion;
    s_.started.push_back(cfg);
  }
  void read_register(std::uint8_t addr, std::uint8_t reg, std::span<std::uint8_t> out) override {
    transfer(addr);
    if (out.size() != 2) note("read of " + std::to_string(out.size()) + " bytes");
    std::uint16_t v = 0;
    if (reg == ads1x15::kConfigRegister) {
      v = s_.config;
      if (s_.busy_left > 0) --s_.busy_left;
      else v |= ads1x15::kConfigOs;
    } else if (reg == ads1x15::kConversionRegister) {
      if (s_.busy_left > 0) note("conversion read before OS = 1");
      v = s_.conversion;
    } else {
      note("read of register " + std::to_string(reg));
    }
    out[0] = static_cast<std::uint8_t>(v >> 8);
    out[1] = static_cast<std::uint8_t>(v & 0xff);
  }

 private:
  void transfer(std::uint8_t addr) {
    ++s_.transfers;
    if (addr != s_.address) throw I2cError(ENXIO, "no acknowledge from " + std::to_string(addr));
    if (s_.fail_after >= 0 && s_.transfers > s_.fail_after) throw I2cError(s_.fail_errno, "injected failure");
  }
  void note(const std::string& what) {
    if (s_.protocol_error.empty()) s_.protocol_error = what;
  }
  FakeAdsState& s_;
};

std::unique_ptr<Source> open_fake(FakeAdsState& s, const std::string& rest) {
  return make_ads1x15_source(std::make_unique<FakeAds>(s), parse_i2c_source_spec(rest));
}

TEST(Ads1x15, ConfigWordOfTheDatasheet) {
  // AIN1 vs GND, +-4.096 V, single shot, 128 SPS, comparator off: OS 1, MUX 101, PGA 001, MODE 1,
  // DR 100, COMP 00011 = 0xD383.
  EXPECT_EQ(ads1x15::single_shot_config(1, 1, 4), 0xD383);
  EXPECT_EQ(ads1x15::single_shot_config(0, 2, 7), 0xC5E3);
  EXPECT_EQ(ads1x15::conversion_counts(Ads1x15Model::ads1115, 0x80, 0x00), -32768);
  EXPECT_EQ(ads1x15::conversion_counts(Ads1x15Model::ads1115, 0x12, 0x34), 0x1234);
  EXPECT_EQ(ads1x15::conversion_counts(Ads1x15Model::ads1015, 0x7F, 0xF0), 2047);
  EXPECT_EQ(ads1x15::conversion_counts(Ads1x15Model::ads1015, 0xFF, 0xF0), -1);
}

TEST(Ads1x15, ReadsEveryChannelInSingleShotWithRightConfig) {
  FakeAdsState s;
  s.volts_counts = {8000, -4000, 16384, 0};
  auto src = open_fake(s, "fake:0x48,channels=acc_x,acc_y,gyro_z,rate=50,fsr=2.048");
  ASSERT_EQ(src->layout().size(), 3U);
  EXPECT_EQ(src->layout().channels[2].name, "gyro_z_V");
  EXPECT_EQ(src->layout().channels[2].unit, Unit::V);
  EXPECT_DOUBLE_EQ(src->info().rate_hz, 50.0);
  Frame f;
  std::int64_t first_t = 0;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_NEAR(f.value[0], 8000 * 2.048 / 32768, 1e-12);
    EXPECT_NEAR(f.value[1], -4000 * 2.048 / 32768, 1e-12);
    EXPECT_NEAR(f.value[2], 1.024, 1e-12);
    // Slot k is due 20 ms x k after the first (50 Hz) and never sampled before it. How late it comes
    // depends on the machine's load; a consumer late by whole periods loses slots, counted as dropped.
    EXPECT_EQ(f.seq, static_cast<std::uint64_t>(i) + src->stats().dropped_frames);
    if (i == 0) first_t = f.t_ns;
    EXPECT_GE(f.t_ns - first_t, static_cast<std::int64_t>(f.seq) * 20'000'000 - 1'000'000) << "frame " << i << " early";
  }
  EXPECT_TRUE(s.protocol_error.empty()) << s.protocol_error;
  ASSERT_EQ(s.started.size(), 15U);
  // 50 Hz x 3 channels x 2 = 300 conversions/s -> 475 SPS (DR 110); PGA 010 for 2.048 V.
  for (std::size_t i = 0; i < s.started.size(); ++i)
    EXPECT_EQ(s.started[i], ads1x15::single_shot_config(static_cast<int>(i % 3), 2, 6)) << i;
  EXPECT_EQ(src->stats().frames, 5U);
}

TEST(Ads1x15, CountsUnitsAds1015AndSaturation) {
  FakeAdsState s;
  s.model = Ads1x15Model::ads1015;
  s.volts_counts = {static_cast<std::int16_t>(2047 * 16), static_cast<std::int16_t>(-100 * 16), 0, 0};
  auto src = open_fake(s, "fake:0x48,chip=ads1015,channels=a,b,units=counts,rate=200");
  EXPECT_EQ(src->layout().channels[0].name, "a_counts");
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(f.value[0], 2047.0);
  EXPECT_EQ(f.value[1], -100.0);
  EXPECT_TRUE(f.is_saturated(0));
  EXPECT_FALSE(f.is_saturated(1));
}

TEST(Ads1x15, PollTimesOutBeforeTheNextSlotAndCountsLateSlotsAsDropped) {
  FakeAdsState s;
  auto src = open_fake(s, "fake:0x48,channels=a,rate=5");  // 200 ms period
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(src->poll(f, 10ms), PollStatus::timeout);
  EXPECT_EQ(src->stats().timeouts, 1U);
  std::this_thread::sleep_for(650ms);  // the consumer stalls: slots 1, 2 are gone
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(f.seq, 3U);
  EXPECT_EQ(src->stats().dropped_frames, 2U);
  EXPECT_EQ(src->stats().sequence_gaps, 1U);
}

TEST(Ads1x15, NoDeviceAtTheAddressNamesBusAndAddress) {
  FakeAdsState s;
  s.address = 0x49;
  const auto e = test::catch_input([&] { open_fake(s, "fake:0x48"); });
  EXPECT_EQ(e.file(), "i2c:/dev/i2c-fake:0x48");
  EXPECT_EQ(e.field(), "address");
  EXPECT_NE(std::string(e.what()).find("no device answers at 0x48 on /dev/i2c-fake"), std::string::npos);
}

TEST(Ads1x15, BusErrorsWhileReadingAreInputErrors) {
  for (const int err : {EIO, ENXIO, ENODEV}) {
    FakeAdsState s;
    s.fail_after = 12;  // the probe and a few conversions work
    s.fail_errno = err;
    auto src = open_fake(s, "fake:0x48,channels=a,rate=300");
    Frame f;
    const auto e = test::catch_input([&] {
      for (int i = 0; i < 100; ++i) src->poll(f, 1s);
    });
    EXPECT_EQ(e.file(), "i2c:/dev/i2c-fake:0x48");
    const std::string w = e.what();
    const char* want = err == ENODEV ? "adapter vanished" : err == ENXIO ? "stopped answering" : "bus error";
    EXPECT_NE(w.find(want), std::string::npos) << w;
  }
}

TEST(Ads1x15, ConversionThatNeverCompletesIsAnError) {
  FakeAdsState s;
  s.busy_reads_per_conversion = 1000;
  auto src = open_fake(s, "fake:0x48,channels=a,rate=400");
  Frame f;
  const auto e = test::catch_input([&] { src->poll(f, 1s); });
  EXPECT_NE(std::string(e.what()).find("never completed"), std::string::npos);
}

TEST(I2cSpec, BadSpecsNameTheField) {
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1"); }).field(), "");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x20"); }).field(), "address");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:zz"); }).field(), "address");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,fsr=3"); }).field(), "fsr");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,chip=mcp3008"); }).field(), "chip");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,channels=a,b,c,d,e"); }).field(), "channels");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,rate=-1"); }).field(), "rate");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,channels=a,a"); }).field(), "channels");
  EXPECT_EQ(test::catch_input([] { parse_i2c_source_spec("1:0x48,speed=1"); }).field(), "speed");
  const auto ok = parse_i2c_source_spec("/dev/i2c-3:0x4b,channels=a+b,rate=20");
  EXPECT_EQ(ok.bus, "/dev/i2c-3");
  EXPECT_EQ(ok.address, 0x4b);
  EXPECT_EQ(ok.channels, (std::vector<std::string>{"a", "b"}));
  FakeAdsState s;  // 4 channels at 200 Hz need 1600 conversions/s: more than the ADS1115's 860
  const auto e = test::catch_input([&] { open_fake(s, "fake:0x48,channels=a,b,c,d,rate=200"); });
  EXPECT_EQ(e.field(), "rate");
}

TEST(I2cSource, BusThatDoesNotExistOrIsNoAdapterNamesIt) {
  const auto e = test::catch_input([] { open_source("i2c:97:0x48"); });
  EXPECT_EQ(e.file(), "/dev/i2c-97");
  EXPECT_NE(std::string(e.what()).find("no such I2C bus"), std::string::npos);
  const auto not_bus = test::write_file("i2c/not-a-bus", "x");
  const auto e2 = test::catch_input([&] { open_source("i2c:" + not_bus.string() + ":0x48"); });
  EXPECT_NE(std::string(e2.what()).find("is not an I2C adapter"), std::string::npos);
}

}  // namespace
}  // namespace memsnav::io
