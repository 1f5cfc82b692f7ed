#include "memsnav/run/run_flow.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/nav/ins.hpp"
#include "memsnav/nav/planar_ekf.hpp"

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

void RunConfig::validate() const {
  if (calibration_points == 0) throw std::invalid_argument("calibration_points must be > 0");
  params.validate();
  if (!nav::make_navigator(method, nav_config()))
    throw std::invalid_argument("unknown method '" + method + "' (navigators: " + nav::navigator_list() + ")");
}

nav::NavConfig RunConfig::nav_config() const {
  nav::NavConfig c;
  c.front_end = nav::front_end(params);
  c.threshold_mps2 = params.threshold_mps2;
  // The test bed is read by its ADC: the stillness detector in counts of that ADC (the filters' stops).
  c.detector = nav::planar::adc_planar_detector(c.front_end);
  return c;
}

nav::ImuConverter converter_for(const Layout& layout, const RunConfig& config, const std::string& where) {
  config.params.validate();
  nav::ImuConverter conv(layout, nav::front_end(config.params), where);
  conv.require(nav::kPlanarAxes, true);
  return conv;
}

RunFlow::RunFlow(RunConfig config, nav::ImuConverter converter, RunObserver* observer)
    : cfg_(std::move(config)), conv_(std::move(converter)), obs_(observer) {
  cfg_.validate();
  nav_ = nav::make_navigator(cfg_.method, cfg_.nav_config());
  conv_.require(nav_->required_axes(), true);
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

namespace {

// Every navigator that has a covariance puts the horizontal position error first in its layout
// (nav/ins.hpp and nav/planar_ekf.hpp: kPos = 0, x then y).
static_assert(nav::ins::kPos == 0 && nav::planar::kPos == 0, "position error leads the covariance layouts");

std::optional<std::array<double, 3>> horizontal_covariance(const nav::NavState& st) {
  if (!st.P || st.P->rows() < 2 || st.P->cols() < 2) return std::nullopt;
  const Eigen::MatrixXd& P = *st.P;
  return std::array<double, 3>{P(0, 0), 0.5 * (P(0, 1) + P(1, 0)), P(1, 1)};
}

}  // namespace

Position RunFlow::local() const {
  const nav::NavState st = nav_->state();
  Position p;
  p.x_m = st.p_nb_n.x();
  p.y_m = st.p_nb_n.y();
  p.heading_deg = nav_->heading_deg();
  p.samples = st.samples;
  p.vx_mps = st.v_nb_n.x();
  p.vy_mps = st.v_nb_n.y();
  p.cov_xy_m2 = horizontal_covariance(st);
  p.still = st.still;
  return p;
}

Position RunFlow::compose(const Position& local) const {
  // Segment-local X/Y are in the frame of the heading held at the segment start; rotate by it
  // (clockwise positive with y to the right: x' = x cos G - y sin G, y' = x sin G + y cos G).
  const double g = units::deg_to_rad(held_.heading_deg);
  const double c = std::cos(g), sn = std::sin(g);
  Position p;
  p.x_m = held_.x_m + local.x_m * c - local.y_m * sn;
  p.y_m = held_.y_m + local.x_m * sn + local.y_m * c;
  p.heading_deg = held_.heading_deg + local.heading_deg;
  p.samples = gathered_;
  p.vx_mps = local.vx_mps * c - local.vy_mps * sn;
  p.vy_mps = local.vx_mps * sn + local.vy_mps * c;
  p.still = local.still;
  if (local.cov_xy_m2) {
    // R P R' of the segment's covariance, plus what was held at its start (independent errors).
    const auto& [xx, xy, yy] = *local.cov_xy_m2;
    std::array<double, 3> cov{c * c * xx - 2.0 * c * sn * xy + sn * sn * yy,
                              c * sn * (xx - yy) + (c * c - sn * sn) * xy,
                              sn * sn * xx + 2.0 * c * sn * xy + c * c * yy};
    if (held_.cov_xy_m2)
      for (std::size_t i = 0; i < 3; ++i) cov[i] += (*held_.cov_xy_m2)[i];
    p.cov_xy_m2 = cov;
  }
  return p;
}

Position RunFlow::position() const {
  if (state_ == State::Gathering && integrating_) return compose(local());
  Position p = held_;
  p.samples = gathered_;
  return p;
}

void RunFlow::finish_segment() {
  if (!integrating_) return;
  Segment& s = segments_.back();
  s.local = local();
  s.samples = s.local.samples;
  held_ = compose(s.local);
  integrating_ = false;
}

void RunFlow::end_gathering(Event e, const std::string& why) {
  finish_segment();
  go(State::Processing, e, why);
}

bool RunFlow::stop(const std::string& reason) {
  switch (state_) {
    case State::Gathering:
      end_gathering(Event::Stop, reason);
      return true;
    case State::CalibratingGyro:
    case State::CalibratingAccelerometers:
      if (!segments_.empty()) {  // stop during a recalibration: keep what was gathered
        go(State::Processing, Event::Stop, reason + " during recalibration (partial calibration discarded)");
      } else {
        failure_ = "stopped (" + reason + ") before the first calibration finished: nothing gathered";
        go(State::Failed, Event::Stop, failure_);
      }
      return true;
    case State::Communicating:
      failure_ = "stopped (" + reason + ") before Start: nothing gathered";
      go(State::Failed, Event::Stop, failure_);
      return true;
    default:
      return false;
  }
}

bool RunFlow::recalibrate() {
  switch (state_) {
    case State::Gathering:
      if (nav_->recalibrate()) return true;  // the navigator re-estimates its biases itself
      nav_->still_start(last_t_ns_.value_or(0));
      finish_segment();
      held_.vx_mps = held_.vy_mps = 0.0;  // the unit is known to be still (file comment)
      held_.still = true;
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
  conv_.convert(f, imu_);
  const double ax = imu_.acc_counts.x(), ay = imu_.acc_counts.y(), gz = imu_.gyro_counts.z();
  const State phase = state_;
  ++used_;
  if (obs_) obs_->on_frame(f, phase);
  const std::size_t n = cfg_.calibration_points;
  const double vpc = cfg_.params.volts_per_count();
  if (phase == State::CalibratingGyro) {
    if (cal_n_ == 0) cal_.gyro_t0_ns = f.t_ns;
    cal_.gyro_t1_ns = f.t_ns;
    sum_g_ += gz;
    if (imu_.gyro_clipped[2]) ++cal_.saturated_points;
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
    if (imu_.acc_clipped[0] || imu_.acc_clipped[1]) ++cal_.saturated_points;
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
      // A new segment from the origin with the new calibration; compose() places it at the held state.
      nav::NavInit init;
      init.t_ns = f.t_ns;
      init.calibration = nav::calibration_from(cal_.bias);
      conv_.set_calibration(init.calibration);
      nav_->reset(init);
      integrating_ = true;
      go(State::Gathering, Event::SampleArrived, "accelerometers calibrated");
    }
    return true;
  }
  // Gathering (the frame was converted with the calibration in force).
  nav_->push(imu_);
  ++gathered_;
  if (obs_) {
    GatheredSample g;
    g.t_ns = f.t_ns;
    g.acc_x_counts = ax;
    g.acc_y_counts = ay;
    g.gyro_counts = gz;
    g.index = gathered_ - 1;
    g.segment = segments_.size() - 1;
    g.position = compose(local());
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
  integrating_ = false;
  failure_ = reason;
  go(State::Failed, Event::Fail, reason);
  return true;
}

}  // namespace memsnav::run
