// Real-time pacing: frames become due at their own time stamps; poll() times out in between.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/io/paced_source.hpp"
#include "memsnav/io/sources.hpp"

using namespace memsnav;
using namespace std::chrono_literals;

namespace {

// Frames at the given times (ns), numbered by the base poll().
class Times : public Source {
 public:
  explicit Times(std::vector<std::int64_t> t) : t_(std::move(t)) {}
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override {
    if (i_ == t_.size()) return false;
    out = Frame{};
    out.t_ns = t_[i_];
    out.value[0] = static_cast<double>(i_++);
    return true;
  }

 private:
  std::vector<std::int64_t> t_;
  std::size_t i_ = 0;
  Layout layout_{{{"x_g", Unit::g}}};
  RecordingInfo info_{"", 0.0, "times", {}, "", 0, ""};
};

// A wall clock that only moves when slept on; records every sleep.
struct FakeClock {
  std::int64_t now = 1'000'000;
  std::vector<std::int64_t> sleeps;
  io::PaceClock clock() {
    io::PaceClock c;
    c.now_ns = [this] { return now; };
    c.sleep_ns = [this](std::int64_t ns) {
      sleeps.push_back(ns);
      now += ns;
    };
    return c;
  }
};

}  // namespace

TEST(PacedSource, DeliversEachFrameAtItsTimeStamp) {
  FakeClock fc;
  io::PacedSource s(std::make_unique<Times>(std::vector<std::int64_t>{5'000, 105'000'000, 305'000'000}), 1.0,
                    fc.clock());
  Frame f;
  const std::int64_t wall0 = fc.now;
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);  // the first frame anchors the schedule: no wait
  EXPECT_EQ(fc.now, wall0);
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(fc.now - wall0, 105'000'000 - 5'000);
  EXPECT_EQ(f.seq, 1U);
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(fc.now - wall0, 305'000'000 - 5'000);
  EXPECT_EQ(f.value[0], 2.0);
  EXPECT_EQ(s.poll(f, 1s), PollStatus::end);
  EXPECT_EQ(s.poll(f, 1s), PollStatus::end);
  EXPECT_EQ(s.stats().frames, 3U);
  EXPECT_EQ(s.stats().timeouts, 0U);
}

TEST(PacedSource, TimesOutWhenTheNextFrameIsNotDueAndKeepsIt) {
  FakeClock fc;
  io::PacedSource s(std::make_unique<Times>(std::vector<std::int64_t>{0, 120'000'000}), 1.0, fc.clock());
  Frame f;
  ASSERT_EQ(s.poll(f, 50ms), PollStatus::frame);
  EXPECT_EQ(s.poll(f, 50ms), PollStatus::timeout);  // due in 120 ms
  EXPECT_EQ(s.poll(f, 50ms), PollStatus::timeout);
  ASSERT_EQ(s.poll(f, 50ms), PollStatus::frame);  // 100 ms slept, 20 ms more
  EXPECT_EQ(f.t_ns, 120'000'000);
  EXPECT_EQ(fc.sleeps, (std::vector<std::int64_t>{50'000'000, 50'000'000, 20'000'000}));
  EXPECT_EQ(s.stats().timeouts, 2U);
}

TEST(PacedSource, SpeedScalesAndZeroMeansAsFastAsPossible) {
  FakeClock fc;
  io::PacedSource s(std::make_unique<Times>(std::vector<std::int64_t>{0, 1'000'000'000, 2'000'000'000}), 4.0,
                    fc.clock());
  Frame f;
  const std::int64_t wall0 = fc.now;
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(fc.now - wall0, 250'000'000);
  s.set_speed(0.0);
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  EXPECT_EQ(fc.now - wall0, 250'000'000);  // no wait at all
  EXPECT_THROW(s.set_speed(-1.0), std::invalid_argument);
}

TEST(PacedSource, ABackloggedConsumerGetsFramesAtOnce) {
  FakeClock fc;
  io::PacedSource s(std::make_unique<Times>(std::vector<std::int64_t>{0, 10'000'000, 20'000'000}), 1.0, fc.clock());
  Frame f;
  ASSERT_EQ(s.poll(f, 1s), PollStatus::frame);
  fc.now += 100'000'000;  // the consumer was busy for 100 ms
  ASSERT_EQ(s.poll(f, 0ns), PollStatus::frame);
  ASSERT_EQ(s.poll(f, 0ns), PollStatus::frame);
  EXPECT_TRUE(fc.sleeps.empty());
}

TEST(PacedSource, ReplaySchemeWrapsAnyRecordingInRealTime) {
  io::SourceOptions o;
  o.frames_hint = 5;
  o.rate_hz = 100.0;
  auto s = io::open_source("replay:sim:stationary", o);
  auto* paced = dynamic_cast<io::PacedSource*>(s.get());
  ASSERT_NE(paced, nullptr);
  EXPECT_EQ(paced->speed(), 1.0);
  const auto t0 = std::chrono::steady_clock::now();
  Frame f;
  std::size_t n = 0;
  std::int64_t first = 0, last = 0;
  while (s->next(f)) {
    if (n == 0) first = f.t_ns;
    last = f.t_ns;
    ++n;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, 5U);
  EXPECT_GE(wall_s, 0.95 * static_cast<double>(last - first) * 1e-9);
  EXPECT_THROW(io::open_source("replay:/no/such/file.csv"), InputError);
}
