// The time policy "rate" (io/retimed_source.hpp, --time-policy rate): times rebuilt from the rate,
// the logger's times checked against them, through the CLI where the user meets it and through
// open_source for streams.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/sources.hpp"

namespace fs = std::filesystem;
using memsnav::test::run_memsnav;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("memsnav_io_time_rate_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

nlohmann::json json_of(const std::string& out) { return nlohmann::json::parse(out.substr(out.find('{'))); }

// n rows of a still IMU (z down) with a wobbling gyro z; row i has logger time t_of(i), s.
fs::path write_file(const std::string& name, int n, const std::function<double(int)>& t_of) {
  const auto p = scratch(name);
  std::ofstream f(p);
  f.precision(12);
  f << "t_s,acc_x_g,acc_y_g,acc_z_g,gyro_x_dps,gyro_y_dps,gyro_z_dps\n";
  for (int i = 0; i < n; ++i)
    f << t_of(i) << ",0.001,-0.002,-1,0.01,0.02," << std::sin(0.37 * i) + 0.001 * (i % 7) << "\n";
  return p;
}

const fs::path& xio_file() {
  static const fs::path p = fs::path(MEMSNAV_SHARED_DATA_DIR) / "xio-ngimu-loop" / "short_walk.csv";
  return p;
}

// A 100 Hz logger whose clock ticks every 20 ms: every other time repeats the one before.
double coarse_clock(int i) { return 0.02 * std::floor(0.01 * i / 0.02 + 1e-9); }

}  // namespace

TEST(TimePolicyRate, XioFileNavigatesWithTimesRebuiltFromItsMeanRate) {
  ASSERT_TRUE(fs::exists(xio_file())) << xio_file();
  const auto r = run_memsnav("navigate " + xio_file().string() + " --time-policy rate --json --quiet");
  ASSERT_EQ(r.rc, 0) << r.out.substr(0, 2000);
  const auto j = json_of(r.out);
  ASSERT_TRUE(j["retimed"].is_object()) << r.out.substr(0, 2000);
  // 16539 rows over 41.618 s: (t_last - t_first) / (n - 1) = 2.5165 ms, 397.38 Hz; 205 repeated stamps.
  EXPECT_NEAR(j["retimed"]["rate_hz"].get<double>(), 16538.0 / 41.61802959, 1e-3);
  EXPECT_FALSE(j["retimed"]["rate_given"].get<bool>());
  EXPECT_EQ(j["retimed"]["logger_duplicates"].get<int>(), 205);
  EXPECT_EQ(j["retimed"]["segments"].get<int>(), 1);
  EXPECT_GT(j["retimed"]["max_offset_s"].get<double>(), 0.0);
  EXPECT_LT(j["retimed"]["max_offset_s"].get<double>(), 16 * 0.0025166);
  EXPECT_EQ(j["samples"].get<int>(), 16539);
  EXPECT_NE(r.out.find("navigate: note: times rebuilt at 397.376 Hz"), std::string::npos) << r.out.substr(0, 2000);
  // The other policies do not re-time (the format's default nudges; keep hands on equal times, which
  // a navigator refuses).
  for (const std::string policy : {"", " --time-policy nudge"}) {
    const auto k = run_memsnav("navigate " + xio_file().string() + policy + " --json --quiet");
    ASSERT_EQ(k.rc, 0) << policy << ": " << k.out.substr(0, 2000);
    EXPECT_TRUE(json_of(k.out)["retimed"].is_null()) << policy;
    EXPECT_EQ(k.out.find("times rebuilt"), std::string::npos) << policy;
  }
}

TEST(TimePolicyRate, XioFileThroughAllanAndPsd) {
  ASSERT_TRUE(fs::exists(xio_file())) << xio_file();
  for (const std::string cmd : {"allan", "psd"}) {
    const std::string args = cmd + " " + xio_file().string() + " --channel gyro_x_dps --json" +
                             (cmd == "allan" ? " --quiet" : "");
    const auto r = run_memsnav(args + " --time-policy rate");
    ASSERT_EQ(r.rc, 0) << cmd << ": " << r.out.substr(0, 2000);
    const auto j = json_of(r.out);
    EXPECT_NEAR(j["rate_hz"].get<double>(), 397.376, 0.01) << cmd;
    bool noted = false;
    for (const auto& n : j["notes"]) noted = noted || n.get<std::string>().find("times rebuilt at 397.376 Hz") == 0;
    EXPECT_TRUE(noted) << cmd << ": " << j["notes"].dump();
    // A given rate within 1 % of the logger's clock: the times are rebuilt from it (400 Hz: 0.66 % off).
    const auto g = run_memsnav(args + " --time-policy rate --rate 400");
    ASSERT_EQ(g.rc, 0) << cmd << ": " << g.out.substr(0, 2000);
    EXPECT_NEAR(json_of(g.out)["rate_hz"].get<double>(), 400.0, 1e-6) << cmd;
  }
}

TEST(TimePolicyRate, DuplicatedStampsOfACoarseClockAreRebuiltAtTheRate) {
  const auto f = write_file("coarse.csv", 3000, coarse_clock);
  for (const std::string cmd : {"psd", "allan"}) {
    const std::string args = cmd + " " + f.string() + " --channel gyro_z_dps --json" + (cmd == "allan" ? " --quiet" : "");
    const auto refused = run_memsnav(args);
    EXPECT_EQ(refused.rc, 2) << cmd << ": " << refused.out.substr(0, 2000);
    EXPECT_NE(refused.out.find(f.string() + ":3: field 't_s': duplicate timestamp"), std::string::npos) << refused.out;
    const auto r = run_memsnav(args + " --time-policy rate");
    ASSERT_EQ(r.rc, 0) << cmd << ": " << r.out.substr(0, 2000);
    // (29.98 s - 0) / 2999 intervals: 100.03 Hz, not the 50 Hz of the clock's ticks.
    EXPECT_NEAR(json_of(r.out)["rate_hz"].get<double>(), 2999.0 / 29.98, 1e-3) << cmd;
    const auto g = run_memsnav(args + " --time-policy rate --rate 100");
    ASSERT_EQ(g.rc, 0) << cmd << ": " << g.out.substr(0, 2000);
    EXPECT_NEAR(json_of(g.out)["rate_hz"].get<double>(), 100.0, 1e-9) << cmd;
  }
  const auto n = run_memsnav("navigate " + f.string() + " --time-policy rate --method planar --json --quiet");
  ASSERT_EQ(n.rc, 0) << n.out.substr(0, 2000);
  EXPECT_EQ(json_of(n.out)["retimed"]["logger_duplicates"].get<int>(), 1500);
}

TEST(TimePolicyRate, StampsThatDisagreeWithTheGivenRateAreRefusedNamingTheLine) {
  const auto f = write_file("coarse-wrong-rate.csv", 3000, coarse_clock);
  for (const std::string cmd : {"psd", "allan", "navigate"}) {
    const auto r = run_memsnav(cmd + " " + f.string() + (cmd == "navigate" ? "" : " --channel gyro_z_dps") + " --time-policy rate --rate 120" +
                               (cmd == "psd" ? "" : cmd == "allan" ? " --quiet" : " --quiet --method planar"));
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out.substr(0, 2000);
    // 20 % off: the rebuilt times run ahead of the logger's by 16 periods (0.133 s) + 1 % after ~0.7 s.
    EXPECT_NE(r.out.find(f.string() + ":"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("field 't_s': the logger's time"), std::string::npos) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("disagree with the given rate"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(TimePolicyRate, GapsAreRefusedUnlessTheCommandSplitsAtThem) {
  // 100 Hz with 2 s missing before row 1500 (line 1501), duplicated stamps on both sides.
  const auto f = write_file("coarse-gap.csv", 3000, [](int i) { return coarse_clock(i) + (i >= 1500 ? 2.0 : 0.0); });
  const auto n = run_memsnav("navigate " + f.string() + " --time-policy rate --method planar --quiet");
  EXPECT_EQ(n.rc, 2) << n.out.substr(0, 2000);
  EXPECT_NE(n.out.find(f.string() + ":1502: field 't_s': time gap of 2.02 s after line 1501"), std::string::npos)
      << n.out;
  const auto a = run_memsnav("allan " + f.string() + " --channel gyro_z_dps --time-policy rate --json --quiet");
  ASSERT_EQ(a.rc, 0) << a.out.substr(0, 2000);
  const auto j = json_of(a.out);
  EXPECT_EQ(j["segments"].get<int>(), 2) << a.out.substr(0, 2000);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 0.1);  // the gap is left out of the estimate
  const auto p = run_memsnav("psd " + f.string() + " --channel gyro_z_dps --time-policy rate --json");
  ASSERT_EQ(p.rc, 0) << p.out.substr(0, 2000);
  EXPECT_EQ(json_of(p.out)["gaps"].size(), 1u) << p.out.substr(0, 2000);
}

TEST(TimePolicyRate, LoggerTimesGoingBackwardsAreStillRefused) {
  const auto f = write_file("backwards.csv", 500, [](int i) { return 0.01 * (i == 200 ? 150 : i); });
  const auto r = run_memsnav("psd " + f.string() + " --channel gyro_z_dps --time-policy rate");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find(f.string() + ":202: field 't_s': time goes backwards"), std::string::npos) << r.out;
}

namespace {

// A stream with its own clock and no nominal rate (a user-registered scheme).
class ClockOnlyStream : public memsnav::Source {
 public:
  explicit ClockOnlyStream(double rate_hz) {
    layout_.channels.push_back(memsnav::ChannelInfo{"gyro_z_dps", memsnav::Unit::dps});
    info_.device = "clockonly:";
    info_.rate_hz = rate_hz;
  }
  const memsnav::Layout& layout() const override { return layout_; }
  const memsnav::RecordingInfo& info() const override { return info_; }
  bool next(memsnav::Frame& out) override {
    if (n_ == 1000) return false;
    // 100 Hz stamped by a 30 ms clock.
    out.t_ns = 30'000'000LL * ((10'000'000LL * n_) / 30'000'000LL);
    out.value[0] = 0.1;
    ++n_;
    stamp(out);
    return true;
  }

 private:
  memsnav::Layout layout_;
  memsnav::RecordingInfo info_;
  long long n_ = 0;
};

}  // namespace

TEST(TimePolicyRate, AStreamNeedsItsRateGivenOrReported) {
  memsnav::io::register_source_scheme("clockonly", [](const std::string& rest, const memsnav::io::SourceOptions&) {
    return std::make_unique<ClockOnlyStream>(rest == "reported" ? 100.0 : 0.0);
  });
  memsnav::io::SourceOptions o;
  o.time_policy = memsnav::TimeAxisOptions::Duplicates::rate;
  try {
    (void)memsnav::io::open_source("clockonly:none", o);
    FAIL() << "a stream without a rate was retimed";
  } catch (const memsnav::InputError& e) {
    EXPECT_EQ(e.field(), "rate_hz");
    EXPECT_NE(std::string(e.what()).find("needs the sample rate given"), std::string::npos) << e.what();
  }
  for (const std::string spec : {"clockonly:none", "clockonly:reported"}) {
    memsnav::io::SourceOptions g = o;
    if (spec == "clockonly:none") g.table_rate_hz = 100.0;
    auto src = memsnav::io::open_source(spec, g);
    const memsnav::io::RetimeInfo* rt = memsnav::io::retime_info(*src);
    ASSERT_NE(rt, nullptr) << spec;
    EXPECT_EQ(rt->rate_of_source, spec == "clockonly:reported");
    memsnav::Frame f;
    long long k = 0;
    while (src->next(f)) {
      ASSERT_EQ(f.t_ns, 10'000'000LL * k) << spec << " frame " << k;
      ++k;
    }
    EXPECT_EQ(k, 1000);
    EXPECT_EQ(src->stats().duplicate_times, 666u) << spec;  // 2 of every 3 stamps repeat the one before
  }
}
