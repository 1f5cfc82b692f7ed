// The recording loop of `memsnav record` (app::execute_record): source -> sink, events and metadata
// through the hooks, the run flow alongside for states, LEDs and the navigator. docs/record.md.
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "memsnav/app/record.hpp"
#include "run_json.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"

namespace memsnav::app {

namespace {

// How long one wait for the source or the panel may last before the stop flag is looked at again.
constexpr std::chrono::milliseconds kPollTimeout{50};

// Events, metadata, LEDs and state reports of one recording.
class Reporter : public run::RunObserver {
 public:
  Reporter(const RecordOptions& o, const RecordHooks& h) : opt_(o), hooks_(h) {}

  void event(std::int64_t t_ns, const std::string& kind, const nlohmann::json& detail) {
    ++events_;
    if (hooks_.on_event) hooks_.on_event(io::RunEvent{t_ns, kind, detail.dump()});
  }
  void meta(const std::string& key, const std::string& value) const {
    if (hooks_.on_meta) hooks_.on_meta(key, value);
  }
  void show(run::State s) const {
    if (opt_.panel) opt_.panel->show(run::led_pattern(s));
  }
  void report(run::State s, std::optional<run::Position> p) const {
    if (!hooks_.on_state) return;
    RecordState r;
    r.t_ns = last_t_;
    r.state = s;
    r.position = p;
    r.frames = frames_;
    r.elapsed_s = frames_ > 0 ? dt_seconds(first_t_, last_t_) : 0.0;
    hooks_.on_state(r);
  }
  void frame_written(std::int64_t t_ns) {
    if (frames_ == 0) first_t_ = t_ns;
    last_t_ = t_ns;
    ++frames_;
  }

  void on_transition(const run::Transition& t) override {
    const auto led = run::led_pattern(t.to);
    nlohmann::json d = {{"from", run::state_name(t.from)}, {"to", run::state_name(t.to)},
                        {"event", run::event_name(t.event)}, {"frames", t.frames},
                        {"led", {{"red", run::led_mode_name(led.red)}, {"blue", run::led_mode_name(led.blue)},
                                 {"yellow", run::led_mode_name(led.yellow)}}}};
    if (!t.reason.empty()) d["reason"] = t.reason;
    event(t.t_ns.value_or(last_t_), "state", d);
    show(t.to);
    state_ = t.to;
    report(t.to, flow_ && flow_->samples_gathered() > 0 ? std::optional(flow_->position()) : std::nullopt);
  }
  void on_calibrated(const run::Calibration& c) override {
    calibrations_.push_back(calibration_json(c));
    event(c.accel_t1_ns, "calibration", calibrations_.back());
  }

  static nlohmann::json calibration_json(const run::Calibration& c) {
    return {{"acc_x_bias_V", c.bias.acc_x_V}, {"acc_y_bias_V", c.bias.acc_y_V}, {"gyro_bias_V", c.bias.gyro_V},
            {"points", c.points}, {"gyro_t_s", {ns_to_seconds(c.gyro_t0_ns), ns_to_seconds(c.gyro_t1_ns)}},
            {"accel_t_s", {ns_to_seconds(c.accel_t0_ns), ns_to_seconds(c.accel_t1_ns)}},
            {"saturated_points", c.saturated_points}};
  }

  const run::RunFlow* flow_ = nullptr;
  run::State state_ = run::State::Idle;
  nlohmann::json calibrations_ = nlohmann::json::array();
  std::uint64_t events_ = 0;
  std::uint64_t frames_ = 0;
  std::int64_t first_t_ = 0, last_t_ = 0;

 private:
  const RecordOptions& opt_;
  const RecordHooks& hooks_;
};

int stop_requests(const RecordHooks& h) { return h.stop_requests ? h.stop_requests() : 0; }

// Waits for Start on the panel. Returns "" when started, else the reason the recording ends before it
// began ("stop requested", "aborted", "stop button", "end of source").
std::string wait_for_start(Source& source, const RecordOptions& o, const RecordHooks& h, RecordResult& r) {
  Frame f;
  for (;;) {
    const int n = stop_requests(h);
    if (n >= 2) return "aborted";
    if (n == 1) return "stop requested";
    const auto wait = o.drain_before_start ? std::chrono::milliseconds(5) : kPollTimeout;
    if (const auto press = o.panel->poll(wait)) {
      if (press->button == io::Button::start) return "";
      if (press->button == io::Button::stop) return "stop button";
    }
    if (!o.drain_before_start) continue;
    for (;;) {
      const PollStatus st = source.poll(f, std::chrono::nanoseconds(0));
      if (st == PollStatus::end) return "end of source";
      if (st == PollStatus::timeout) break;
      ++r.frames_before_start;
    }
  }
}

// Reacts to the panel during recording: true when Stop was pressed.
bool handle_panel(const RecordOptions& o, run::RunFlow* flow, Reporter& rep) {
  if (!o.panel) return false;
  const auto press = o.panel->poll(std::chrono::nanoseconds(0));
  if (!press) return false;
  if (press->button == io::Button::stop) return true;
  if (press->button == io::Button::recalibrate) {
    const bool accepted = flow && flow->recalibrate();
    rep.event(rep.last_t_, "recalibrate", {{"accepted", accepted}});
  }
  return false;
}

// The navigator's end of the run ("processes at stop"): final position, or why there is none.
// `reason` is why the recording ended (RecordResult::stop_reason): the flow's stop transition says it.
void finish_navigation(run::RunFlow& flow, const std::string& reason, Reporter& rep, RecordResult& r) {
  if (flow.state() == run::State::Gathering || flow.state() == run::State::CalibratingGyro ||
      flow.state() == run::State::CalibratingAccelerometers) {
    if (reason == "end of source") flow.source_exhausted();
    else flow.stop(reason);
  }
  if (flow.state() == run::State::Processing) {
    if (flow.samples_gathered() >= 2) {
      r.position = flow.position();
      flow.processing_done();
    } else {
      flow.fail("fewer than 2 samples gathered");
    }
  } else if (flow.state() == run::State::Communicating) {
    flow.fail("not started");
  }
  if (!r.position) r.navigation_note = flow.failure().empty() ? "no samples gathered" : flow.failure();
  r.state = flow.state();
  rep.meta("calibration", rep.calibrations_.dump());
}

}  // namespace

std::string timing_json(const TimingSummary& t, const SourceStats& s) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const auto& g : t.gap_list) gaps.push_back({{"t_s", ns_to_seconds(g.t_ns)}, {"interval_s", ns_to_seconds(g.interval_ns)}});
  const nlohmann::json j = {
      {"frames", t.frames}, {"first_t_s", ns_to_seconds(t.first_t_ns)}, {"last_t_s", ns_to_seconds(t.last_t_ns)},
      {"duration_s", t.duration_s}, {"rate_hz", t.rate_hz},
      {"interval_s", {{"mean", t.interval_mean_s}, {"std", t.interval_std_s}, {"min", t.interval_min_s},
                      {"max", t.interval_max_s}}},
      {"reference_interval_s", t.reference_interval_s}, {"gap_threshold_s", t.gap_threshold_s},
      {"gaps", t.gaps}, {"gap_list", gaps}, {"sequence_gaps", t.sequence_gaps},
      {"dropped_frames", t.dropped_frames}, {"sequence_resets", t.sequence_resets},
      {"source", {{"frames", s.frames}, {"sequence_gaps", s.sequence_gaps}, {"dropped_frames", s.dropped_frames},
                  {"timeouts", s.timeouts}, {"time_gaps", s.time_gaps}, {"duplicate_times", s.duplicate_times}}}};
  return j.dump();
}

RecordResult execute_record(Source& source, io::RecordingSink& sink, const RecordOptions& o, const RecordHooks& h) {
  RecordResult r;
  r.out = sink.path();
  Reporter rep(o, h);
  std::unique_ptr<run::RunFlow> flow;
  if (o.navigation) {
    const std::string where = source.info().device.empty() ? source.position().file : source.info().device;
    flow = std::make_unique<run::RunFlow>(*o.navigation, run::converter_for(source.layout(), *o.navigation, where), &rep);
    rep.flow_ = flow.get();
  }
  sink.open(source.layout(), source.info());
  for (const auto& [k, v] : o.meta) rep.meta(k, v);
  if (flow) flow->source_ready();
  else rep.show(run::State::Communicating);

  TimingStats timing(o.timing);
  const auto finish = [&](const std::string& reason) {
    r.stop_reason = reason;
    r.aborted = reason == "aborted";
    r.frames = rep.frames_;
    r.timing = timing.summary();
    r.source = source.stats();
    r.timing_json = timing_json(r.timing, r.source);
    if (!r.aborted) {
      rep.event(rep.last_t_, "stop", {{"reason", reason}, {"frames", rep.frames_}});
      if (flow) {
        finish_navigation(*flow, reason, rep, r);
        if (r.position) {
          nlohmann::json p = position_json(*r.position);
          p["method"] = o.navigation->method;
          rep.event(rep.last_t_, "result", p);
          rep.meta("result", p.dump());
        }
      } else {
        r.navigation_note = "no navigator";
        rep.show(run::State::Done);
      }
    }
    r.events = rep.events_;
    return r;
  };

  if (o.panel && o.panel->has_buttons()) {  // a panel without buttons ("none"): Start is implicit
    const std::string why = wait_for_start(source, o, h, r);
    if (!why.empty()) return finish(why);
  }
  if (flow) flow->start();
  else rep.show(run::State::Gathering);

  Frame f;
  std::int64_t next_position = 0, next_state = 0;
  for (;;) {
    const int n = stop_requests(h);
    if (n >= 2) return finish("aborted");
    if (n == 1) return finish("stop requested");
    if (handle_panel(o, flow.get(), rep)) return finish("stop button");
    const PollStatus st = source.poll(f, kPollTimeout);
    if (st == PollStatus::timeout) continue;
    if (st == PollStatus::end) return finish("end of source");
    if (o.duration_ns > 0 && rep.frames_ > 0 && f.t_ns - rep.first_t_ >= o.duration_ns) return finish("duration");
    try {
      sink.write(f);
    } catch (const std::invalid_argument& e) {  // a frame the store cannot keep (not a count, not finite)
      throw InputError(source.position().file, source.position_line(), "", e.what());
    }
    timing.add(f.t_ns, f.seq);
    rep.frame_written(f.t_ns);
    if (rep.frames_ == 1) {
      rep.event(f.t_ns, "start", {{"mode", o.mode}, {"frames_before_start", r.frames_before_start}});
      next_position = f.t_ns + o.position_every_ns;
      next_state = f.t_ns;
    }
    if (flow && flow->wants_frames()) {
      try {
        flow->sample(f);
      } catch (const std::invalid_argument& e) {
        throw InputError(source.position().file, source.position_line(), "t_s", e.what());
      }
    }
    const bool gathering = flow && flow->state() == run::State::Gathering && flow->samples_gathered() > 0;
    if (o.position_every_ns > 0 && gathering && f.t_ns >= next_position) {
      next_position = f.t_ns + o.position_every_ns;
      nlohmann::json p = position_json(flow->position());
      rep.event(f.t_ns, "position", p);
    }
    if (f.t_ns >= next_state) {
      next_state = f.t_ns + o.state_every_ns;
      rep.report(flow ? flow->state() : run::State::Gathering, gathering ? std::optional(flow->position()) : std::nullopt);
    }
  }
}

}  // namespace memsnav::app
