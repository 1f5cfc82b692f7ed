// app::execute_record: frames, events, metadata, stop reasons (end, duration, stop request, abort,
// panel buttons), the navigator alongside (same result as `memsnav run` on the same data), timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/app/record.hpp"
#include "memsnav/app/run_session.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/legacy/params.hpp"
#include "record_fakes.hpp"
#include "scratch.hpp"
#include "cli_run.hpp"

using namespace memsnav;
namespace fs = std::filesystem;

namespace {

using memsnav::test::sample_run_csv;

run::RunConfig testbed_config() {
  run::RunConfig c;
  c.params = legacy::params_from_testbed(io::load_testbed("testbed-2007"));
  c.calibration_points = 50;
  return c;
}

// Still unit at mid-scale counts, frames every 10 ms; optional sequence jump and timeouts.
class Synthetic : public Source {
 public:
  explicit Synthetic(std::size_t n, std::size_t timeouts_every = 0) : n_(n), timeouts_every_(timeouts_every) {}
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override {
    if (i_ == n_) return false;
    out = Frame{};
    out.t_ns = static_cast<std::int64_t>(i_) * 10'000'000;
    out.value[0] = 514;
    out.value[1] = 509;
    out.value[2] = 513;
    out.seq = i_ + (i_ >= jump_at_ ? jump_by_ : 0);
    ++i_;
    ++stats_.frames;
    return true;
  }
  PollStatus poll(Frame& out, std::chrono::nanoseconds t) override {
    if (timeouts_every_ > 0 && ++polls_ % timeouts_every_ == 0) {
      ++stats_.timeouts;
      return PollStatus::timeout;
    }
    return Source::poll(out, t);
  }
  std::size_t jump_at_ = static_cast<std::size_t>(-1);
  std::uint64_t jump_by_ = 0;

 private:
  std::size_t n_, timeouts_every_, i_ = 0, polls_ = 0;
  Layout layout_{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  RecordingInfo info_{"testbed-2007", 100.0, "synthetic", {}, "", 0, "test"};
};

struct Captured {
  std::vector<io::RunEvent> events;
  std::vector<std::pair<std::string, std::string>> meta;
  std::vector<app::RecordState> states;
  app::RecordHooks hooks() {
    app::RecordHooks h;
    h.on_event = [this](const io::RunEvent& e) { events.push_back(e); };
    h.on_meta = [this](const std::string& k, const std::string& v) { meta.emplace_back(k, v); };
    h.on_state = [this](const app::RecordState& s) { states.push_back(s); };
    return h;
  }
  std::vector<std::string> kinds() const {
    std::vector<std::string> k;
    for (const auto& e : events) k.push_back(e.kind);
    return k;
  }
  std::size_t count(const std::string& kind) const {
    return static_cast<std::size_t>(std::count_if(events.begin(), events.end(), [&](const auto& e) { return e.kind == kind; }));
  }
  const io::RunEvent* first(const std::string& kind) const {
    for (const auto& e : events)
      if (e.kind == kind) return &e;
    return nullptr;
  }
  std::string meta_value(const std::string& key) const {
    for (const auto& [k, v] : meta)
      if (k == key) return v;
    return {};
  }
};

}  // namespace

// The bundled recording through the recorder gives the same final position as `memsnav run`.
TEST(Record, NavigatorAlongsideMatchesTheRunFlowOnTheBundledRecording) {
  auto src = io::open_source("csv:" + sample_run_csv().string());
  test::MemorySink sink;
  app::RecordOptions o;
  o.navigation = testbed_config();
  Captured c;
  const auto r = app::execute_record(*src, sink, o, c.hooks());
  EXPECT_EQ(r.stop_reason, "end of source");
  EXPECT_FALSE(r.aborted);
  EXPECT_EQ(r.frames, 220U);
  EXPECT_EQ(sink.frames(), 220U);
  EXPECT_TRUE(sink.opened);
  EXPECT_FALSE(sink.closed);  // the caller stores timing, then closes
  ASSERT_TRUE(r.position.has_value()) << r.navigation_note;
  EXPECT_EQ(r.state, run::State::Done);

  memsnav::test::ScratchDir tmp("record-vs-run");
  auto src2 = io::open_source("csv:" + sample_run_csv().string());
  app::RunSessionOptions ro;
  ro.config = testbed_config();
  ro.out = tmp / "run";
  ro.source_spec = "csv:" + sample_run_csv().string();
  ro.version = "test";
  const auto run_result = app::execute_run(*src2, ro);
  EXPECT_EQ(r.position->x_m, run_result.position.x_m);
  EXPECT_EQ(r.position->y_m, run_result.position.y_m);
  EXPECT_EQ(r.position->heading_deg, run_result.position.heading_deg);
  EXPECT_EQ(r.position->samples, run_result.position.samples);

  // Events: start with the first frame, state changes, the calibration, positions, stop, result.
  ASSERT_FALSE(c.events.empty());
  EXPECT_EQ(c.count("start"), 1U);
  const io::RunEvent* start = c.first("start");
  const io::RunEvent* result = c.first("result");
  const io::RunEvent* stop_event = c.first("stop");
  ASSERT_TRUE(start && result && stop_event);
  EXPECT_EQ(start->t_ns, sink.written().front().t_ns);
  EXPECT_EQ(c.count("calibration"), 1U);
  EXPECT_EQ(c.count("stop"), 1U);
  EXPECT_EQ(c.count("result"), 1U);
  EXPECT_GE(c.count("state"), 4U);  // communicating, calibrating x2, gathering, processing, done
  const double span_s = static_cast<double>(sink.written().back().t_ns - sink.written().front().t_ns) * 1e-9;
  EXPECT_GE(c.count("position"), static_cast<std::size_t>(span_s / 3.0));  // about 1 per data second while gathering
  EXPECT_LE(c.count("position"), static_cast<std::size_t>(span_s) + 1);
  const auto res = nlohmann::json::parse(result->detail_json);
  EXPECT_EQ(res["x_m"].get<double>(), r.position->x_m);
  EXPECT_EQ(res["method"], "legacy");
  const auto stop = nlohmann::json::parse(stop_event->detail_json);
  EXPECT_EQ(stop["reason"], "end of source");
  for (std::size_t i = 1; i < c.events.size(); ++i) EXPECT_GE(c.events[i].t_ns, c.events[i - 1].t_ns) << i;
  // Metadata: the calibration and the result at the end.
  const auto cal = nlohmann::json::parse(c.meta_value("calibration"));
  ASSERT_EQ(cal.size(), 1U);
  EXPECT_EQ(cal[0]["points"], 50);
  EXPECT_FALSE(c.meta_value("result").empty());
  // on_state: states and positions at about 10 per data second.
  EXPECT_GE(c.states.size(), static_cast<std::size_t>(span_s * 5));
  EXPECT_TRUE(std::any_of(c.states.begin(), c.states.end(), [](const auto& s) { return s.position.has_value(); }));
  // Timing of the 0.165 s clock.
  EXPECT_EQ(r.timing.frames, 220U);
  EXPECT_NEAR(r.timing.interval_mean_s, 0.165, 0.01);
  const auto tj = nlohmann::json::parse(r.timing_json);
  EXPECT_EQ(tj["frames"], 220);
  EXPECT_EQ(tj["source"]["frames"], 220);
}

TEST(Record, DurationIsDataTimeAndMetaComesFirst) {
  Synthetic src(1000);
  test::MemorySink sink;
  app::RecordOptions o;
  o.duration_ns = 1'000'000'000;
  o.meta = {{"k", "v"}};
  Captured c;
  const auto r = app::execute_record(src, sink, o, c.hooks());
  EXPECT_EQ(r.stop_reason, "duration");
  EXPECT_EQ(r.frames, 100U);  // t - t0 < 1 s
  EXPECT_EQ(sink.written().back().t_ns, 990'000'000);
  ASSERT_FALSE(c.meta.empty());
  EXPECT_EQ(c.meta.front(), (std::pair<std::string, std::string>{"k", "v"}));
  EXPECT_FALSE(r.position.has_value());
  EXPECT_EQ(r.navigation_note, "no navigator");
  EXPECT_NEAR(r.timing.rate_hz, 100.0, 1e-9);
}

TEST(Record, StopRequestStopsCleanlyAndASecondOneAborts) {
  for (const int requests : {1, 2}) {
    Synthetic src(100000, 7);  // times out now and then, like a device
    test::MemorySink sink;
    app::RecordOptions o;
    o.navigation = testbed_config();
    Captured c;
    app::RecordHooks h = c.hooks();
    h.stop_requests = [&] { return sink.frames() >= 300 ? requests : 0; };
    const auto r = app::execute_record(src, sink, o, h);
    EXPECT_EQ(r.frames, 300U);
    if (requests == 1) {
      EXPECT_EQ(r.stop_reason, "stop requested");
      EXPECT_FALSE(r.aborted);
      EXPECT_EQ(c.count("stop"), 1U);
      ASSERT_TRUE(r.position.has_value());
      EXPECT_EQ(r.position->samples, 200U);  // 300 - 2 x 50 calibration frames
      EXPECT_NEAR(r.position->x_m, 0.0, 0.5);
    } else {
      EXPECT_EQ(r.stop_reason, "aborted");
      EXPECT_TRUE(r.aborted);
      EXPECT_EQ(c.count("stop"), 0U);
      EXPECT_FALSE(r.position.has_value());
    }
    EXPECT_GT(r.source.timeouts, 0U);
  }
}

TEST(Record, StandaloneWaitsForStartRecalibratesAndStopsOnTheButton) {
  Synthetic src(100000);
  test::MemorySink sink;
  // Calls 0-3 wait for Start (each drains what is there); then one poll per frame.
  test::ScriptedPanel panel({{3, io::Button::start}, {200, io::Button::recalibrate}, {400, io::Button::stop}});
  app::RecordOptions o;
  o.mode = "standalone";
  o.navigation = testbed_config();
  o.panel = &panel;
  o.drain_before_start = false;
  Captured c;
  const auto r = app::execute_record(src, sink, o, c.hooks());
  EXPECT_EQ(r.stop_reason, "stop button");
  EXPECT_EQ(r.frames_before_start, 0U);
  EXPECT_EQ(r.frames, 396U);  // polls 4 .. 399 each wrote a frame
  EXPECT_EQ(sink.written().front().t_ns, 0);
  EXPECT_EQ(c.count("recalibrate"), 1U);
  EXPECT_EQ(c.count("calibration"), 2U);  // the first one and the recalibration
  ASSERT_TRUE(r.position.has_value());
  EXPECT_EQ(r.position->samples, 396U - 4 * 50U);
  // LEDs: red (waiting), blue on (gyro), yellow blinking, blue blinking (gathering), ..., off at the end.
  const auto has = [&](run::State s) {
    return std::find(panel.shown.begin(), panel.shown.end(), run::led_pattern(s)) != panel.shown.end();
  };
  EXPECT_TRUE(has(run::State::Communicating));
  EXPECT_TRUE(has(run::State::CalibratingGyro));
  EXPECT_TRUE(has(run::State::CalibratingAccelerometers));
  EXPECT_TRUE(has(run::State::Gathering));
  EXPECT_EQ(panel.shown.back(), run::led_pattern(run::State::Done));
}

TEST(Record, WaitingForStartDrainsALiveSource) {
  Synthetic src(100000, 5);  // every 5th poll times out: the "device" has nothing more for now
  test::MemorySink sink;
  test::ScriptedPanel panel({{2, io::Button::start}, {52, io::Button::stop}});
  app::RecordOptions o;
  o.panel = &panel;
  o.drain_before_start = true;
  const auto r = app::execute_record(src, sink, o);
  EXPECT_EQ(r.frames_before_start, 8U);  // two waits, 4 frames each up to the timeout
  EXPECT_EQ(r.frames, 40U);               // panel calls 3 .. 51: 49 source polls, 9 of them timeouts
  EXPECT_EQ(sink.written().front().t_ns, static_cast<std::int64_t>(r.frames_before_start) * 10'000'000);
}

TEST(Record, StopBeforeStartRecordsNothing) {
  Synthetic src(100);
  test::MemorySink sink;
  test::ScriptedPanel panel({{5, io::Button::stop}});
  app::RecordOptions o;
  o.panel = &panel;
  o.drain_before_start = false;
  o.navigation = testbed_config();
  Captured c;
  const auto r = app::execute_record(src, sink, o, c.hooks());
  EXPECT_EQ(r.stop_reason, "stop button");
  EXPECT_EQ(r.frames, 0U);
  EXPECT_FALSE(r.position.has_value());
  EXPECT_FALSE(r.navigation_note.empty());
  EXPECT_EQ(c.count("start"), 0U);
}

TEST(Record, SequenceJumpIsCountedAsDroppedFrames) {
  Synthetic src(50);
  src.jump_at_ = 20;
  src.jump_by_ = 3;
  test::MemorySink sink;
  const auto r = app::execute_record(src, sink, app::RecordOptions{});
  EXPECT_EQ(r.timing.sequence_gaps, 1U);
  EXPECT_EQ(r.timing.dropped_frames, 3U);
  EXPECT_EQ(nlohmann::json::parse(r.timing_json)["dropped_frames"], 3);
}
