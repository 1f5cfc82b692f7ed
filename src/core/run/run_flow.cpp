#include "memsnav/run/run_flow.hpp"

#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::run {

std::string_view state_name(State s) {
  switch (s) {
    case State::Idle: return "idle";
    case State::Communicating: return "communicating";
    case State::CalibratingGyro: return "calibrating_gyro";
    case State::CalibratingAccelerometers: return "calibrating_accelerometers";
    case State::Gathering: return "gathering";
    case State::Processing: return "processing";
    case State::Done: return "done";
    case State::Failed: return "failed";
  }
  return "?";
}

std::string_view event_name(Event e) {
  switch (e) {
    case Event::SourceReady: return "source_ready";
    case Event::Start: return "start";
    case Event::Stop: return "stop";
    case Event::Recalibrate: return "recalibrate";
    case Event::SampleArrived: return "sample";
    case Event::SourceExhausted: return "source_exhausted";
    case Event::TargetReached: return "target_reached";
    case Event::ProcessingDone: return "processing_done";
    case Event::Fail: return "fail";
  }
  return "?";
}

LedPattern led_pattern(State s) {
  LedPattern p;
  switch (s) {
    case State::Communicating: p.red = LedMode::on; break;
    case State::CalibratingGyro: p.blue = LedMode::on; break;
    case State::CalibratingAccelerometers: p.yellow = LedMode::blinking; break;
    case State::Gathering: p.blue = LedMode::blinking; break;
    case State::Failed: p.red = LedMode::blinking; break;
    case State::Idle:
    case State::Processing:
    case State::Done: break;
  }
  return p;
}

std::string_view led_mode_name(LedMode m) {
  switch (m) {
    case LedMode::off: return "off";
    case LedMode::on: return "on";
    case LedMode::blinking: return "blinking";
  }
  return "?";
}

std::string led_description(State s) {
  switch (s) {
    case State::Idle: return "all off (no source)";
    case State::Communicating: return "red on (communicating with the ADC, waiting for Start)";
    case State::CalibratingGyro: return "blue on (calibrating the gyroscope)";
    case State::CalibratingAccelerometers: return "yellow blinking (calibrating the accelerometers)";
    case State::Gathering: return "blue blinking (gathering data)";
    case State::Processing: return "all off (processing)";
    case State::Done: return "all off (done)";
    case State::Failed: return "red blinking (failed)";
  }
  return "?";
}

namespace {
// counts per channel unit, or 0 when the unit cannot be turned into counts without a sensitivity.
double to_counts_factor(Unit u, const legacy::Params& p) {
  switch (u) {
    case Unit::counts: return 1.0;
    case Unit::V: return 1.0 / p.volts_per_count();
    case Unit::mV: return units::mV_to_V(1.0) / p.volts_per_count();
    default: return 0.0;
  }
}

std::pair<std::size_t, double> find_channel(const Layout& layout, const legacy::Params& p, std::string_view stem,
                                            const std::string& where) {
  // Prefer raw counts, then volts, then millivolts.
  for (const char* suffix : {"counts", "V", "mV"}) {
    const std::string name = std::string(stem) + "_" + suffix;
    if (auto i = layout.find(name)) return {*i, to_counts_factor(layout.channels[*i].unit, p)};
  }
  std::string avail;
  for (const auto& c : layout.channels) avail += (avail.empty() ? "" : ", ") + c.name;
  throw InputError(where, 0, std::string(stem) + "_counts",
                   "the run needs channel " + std::string(stem) + "_counts (or _V/_mV); available: " +
                       (avail.empty() ? "none" : avail));
}
}  // namespace

ChannelMap map_channels(const Layout& layout, const legacy::Params& params, const std::string& where) {
  params.validate();
  ChannelMap m;
  std::tie(m.acc_x, m.acc_x_to_counts) = find_channel(layout, params, "acc_x", where);
  std::tie(m.acc_y, m.acc_y_to_counts) = find_channel(layout, params, "acc_y", where);
  std::tie(m.gyro, m.gyro_to_counts) = find_channel(layout, params, "gyro_z", where);
  return m;
}

void RunConfig::validate() const {
  if (calibration_points == 0) throw std::invalid_argument("calibration_points must be > 0");
  params.validate();
}

RunFlow::RunFlow(RunConfig config, ChannelMap channels, RunObserver* observer)
    : cfg_(std::move(config)), map_(channels), obs_(observer) {
  cfg_.validate();
  if (map_.acc_x >= kMaxChannels || map_.acc_y >= kMaxChannels || map_.gyro >= kMaxChannels)
    throw std::invalid_argument("channel index beyond kMaxChannels");
}

bool RunFlow::wants_frames() const {
  return state_ == State::Communicating || state_ == State::CalibratingGyro ||
         state_ == State::CalibratingAccelerometers || state_ == State::Gathering;
}

void RunFlow::go(State to, Event e, std::string reason) {
  Transition t{state_, to, e, frames_, last_t_ns_, std::move(reason)};
  state_ = to;
  log_.push_back(t);
  if (obs_) obs_->on_transition(log_.back());
}

bool RunFlow::source_ready() {
  if (state_ != State::Idle) return false;
  go(State::Communicating, Event::SourceReady);
  return true;
}

void RunFlow::begin_calibration() {
  cal_ = Calibration{};
  cal_.points = cfg_.calibration_points;
  cal_.first_frame = used_;
  cal_n_ = 0;
  sum_g_ = sum_x_ = sum_y_ = 0.0;
}

bool RunFlow::start() {
  if (state_ != State::Communicating) return false;
  begin_calibration();
  go(State::CalibratingGyro, Event::Start);
  return true;
}

Position RunFlow::compose(const legacy::Result& local) const {
  // Segment-local X/Y are in the frame of the heading held at the segment start; rotate by it
  // (clockwise positive with y to the right: x' = x cos G - y sin G, y' = x sin G + y cos G).
  const double g = units::deg_to_rad(held_.heading_deg);
  Position p;
  p.x_m = held_.x_m + local.x_m * std::cos(g) - local.y_m * std::sin(g);
  p.y_m = held_.y_m + local.x_m * std::sin(g) + local.y_m * std::cos(g);
  p.heading_deg = held_.heading_deg + local.heading_deg;
  p.samples = gathered_;
  return p;
}

Position RunFlow::position() const {
  if (state_ == State::Gathering && integ_) return compose(integ_->result());
  Position p = held_;
  p.samples = gathered_;
  return p;
}

void RunFlow::finish_segment() {
  if (!integ_) return;
  Segment& s = segments_.back();
  s.local = integ_->result();
  s.samples = integ_->samples();
  held_ = compose(s.local);
  integ_.reset();
}

void RunFlow::end_gathering(Event e, const std::string& why) {
  finish_segment();
  go(State::Processing, e, why);
}

bool RunFlow::stop() {
  switch (state_) {
    case State::Gathering:
      end_gathering(Event::Stop, "stop button");
      return true;
    case State::CalibratingGyro:
    case State::CalibratingAccelerometers:
      if (!segments_.empty()) {  // stop during a recalibration: keep what was gathered
        go(State::Processing, Event::Stop, "stop button during recalibration (partial calibration discarded)");
      } else {
        failure_ = "stopped before the first calibration finished: nothing gathered";
        go(State::Failed, Event::Stop, failure_);
      }
      return true;
    case State::Communicating:
      failure_ = "stopped before Start: nothing gathered";
      go(State::Failed, Event::Stop, failure_);
      return true;
    default:
      return false;
  }
}

bool RunFlow::recalibrate() {
  switch (state_) {
    case State::Gathering:
      finish_segment();
      begin_calibration();
      go(State::CalibratingGyro, Event::Recalibrate, "recalibrate at a stop: position held, velocity zeroed");
      return true;
    case State::CalibratingGyro:
    case State::CalibratingAccelerometers:
      begin_calibration();
      go(State::CalibratingGyro, Event::Recalibrate, "calibration restarted");
      return true;
    default:
      return false;
  }
}

bool RunFlow::sample(const Frame& f) {
  if (last_t_ns_ && f.t_ns <= *last_t_ns_)
    throw std::invalid_argument("frame times must strictly increase (" + std::to_string(f.t_ns) + " ns after " +
                                std::to_string(*last_t_ns_) + " ns)");
  if (state_ == State::Idle || finished() || state_ == State::Processing) return false;
  ++frames_;
  last_t_ns_ = f.t_ns;
  if (state_ == State::Communicating) {
    ++dropped_before_start_;
    return false;
  }
  const double ax = f.value[map_.acc_x] * map_.acc_x_to_counts;
  const double ay = f.value[map_.acc_y] * map_.acc_y_to_counts;
  const double gz = f.value[map_.gyro] * map_.gyro_to_counts;
  const State phase = state_;
  ++used_;
  if (obs_) obs_->on_frame(f, phase);
  const std::size_t n = cfg_.calibration_points;
  const double vpc = cfg_.params.volts_per_count();
  if (phase == State::CalibratingGyro) {
    if (cal_n_ == 0) cal_.gyro_t0_ns = f.t_ns;
    cal_.gyro_t1_ns = f.t_ns;
    sum_g_ += gz;
    if (f.is_saturated(map_.gyro)) ++cal_.saturated_points;
    if (++cal_n_ == n) {
      cal_.bias.gyro_V = sum_g_ / static_cast<double>(n) * vpc;
      cal_n_ = 0;
      go(State::CalibratingAccelerometers, Event::SampleArrived, "gyro calibrated");
    }
    return true;
  }
  if (phase == State::CalibratingAccelerometers) {
    if (cal_n_ == 0) cal_.accel_t0_ns = f.t_ns;
    cal_.accel_t1_ns = f.t_ns;
    sum_x_ += ax;
    sum_y_ += ay;
    if (f.is_saturated(map_.acc_x) || f.is_saturated(map_.acc_y)) ++cal_.saturated_points;
    if (++cal_n_ == n) {
      cal_.bias.acc_x_V = sum_x_ / static_cast<double>(n) * vpc;
      cal_.bias.acc_y_V = sum_y_ / static_cast<double>(n) * vpc;
      cal_n_ = 0;
      calibrations_.push_back(cal_);
      if (obs_) obs_->on_calibrated(cal_);
      Segment s;
      s.calibration = cal_;
      s.start = held_;
      s.start.samples = gathered_;
      s.first_sample = gathered_;
      segments_.push_back(s);
      integ_.emplace(cfg_.params, cal_.bias);
      go(State::Gathering, Event::SampleArrived, "accelerometers calibrated");
    }
    return true;
  }
  // Gathering.
  integ_->push(f.t_ns, ax, ay, gz);
  ++gathered_;
  if (obs_) {
    GatheredSample g;
    g.t_ns = f.t_ns;
    g.acc_x_counts = ax;
    g.acc_y_counts = ay;
    g.gyro_counts = gz;
    g.index = gathered_ - 1;
    g.segment = segments_.size() - 1;
    g.position = compose(integ_->result());
    obs_->on_sample(g);
  }
  if (cfg_.samples > 0 && gathered_ >= cfg_.samples)
    end_gathering(Event::TargetReached, std::to_string(cfg_.samples) + " samples gathered");
  return true;
}

bool RunFlow::source_exhausted() {
  switch (state_) {
    case State::Gathering:
      end_gathering(Event::SourceExhausted, "end of source");
      return true;
    case State::CalibratingGyro:
    case State::CalibratingAccelerometers:
      if (!segments_.empty()) {
        go(State::Processing, Event::SourceExhausted, "end of source during recalibration (partial calibration discarded)");
      } else {
        failure_ = std::string("source ended during ") +
                   (state_ == State::CalibratingGyro ? "gyro" : "accelerometer") + " calibration after " +
                   std::to_string(cal_n_) + " of " + std::to_string(cfg_.calibration_points) + " points";
        go(State::Failed, Event::SourceExhausted, failure_);
      }
      return true;
    case State::Communicating:
    case State::Idle:
      failure_ = "source ended before Start";
      go(State::Failed, Event::SourceExhausted, failure_);
      return true;
    default:
      return false;
  }
}

bool RunFlow::processing_done() {
  if (state_ != State::Processing) return false;
  go(State::Done, Event::ProcessingDone);
  return true;
}

bool RunFlow::fail(const std::string& reason) {
  if (finished()) return false;
  integ_.reset();
  failure_ = reason;
  go(State::Failed, Event::Fail, reason);
  return true;
}

}  // namespace memsnav::run
