#pragma once
// The test-bed run of report 5.3 / 5.4 as a pure state machine (no I/O, no clock): wait for Start,
// calibrate the gyro on N frames, then the accelerometers on the next N frames (5.2.1), gather M frames
// (or until Stop / end of source), process. Frames become SI samples in the one conversion stage
// (nav::ImuConverter) and are integrated by a navigator chosen by name (RunConfig::method; default
// "legacy", the report's pipeline, bit-identical to `memsnav process`). The states are the report's notification LEDs (5.1), so a
// hardware backend drives real LEDs from led_pattern(state()); the app layer (memsnav run) drives
// files and console from the observer. See docs/run.md for the state/LED table and event rules.
//
// Recalibrate (report conclusion 7: "when the user knows the system is stationary they could press a
// button alerting the system to recalibrate"): during Gathering it closes the current segment, keeps
// the position and heading reached, sets the velocity to zero (the unit is known to be still), and
// calibrates again (gyro N frames, then accelerometers N frames). Frames used for a recalibration are
// not integrated (position held). Gathering then resumes with the new biases, continuing from the held
// position/heading: global = p0 + R(G0) * segment-local, heading = G0 + G_segment (clockwise positive).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/legacy/pipeline.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::run {

/// Named states of a run; each has an LED pattern (report 5.1).
enum class State {
  Idle,                       ///< no source yet; all LEDs off
  Communicating,              ///< source (ADC) connected, waiting for Start; red LED on
  CalibratingGyro,            ///< averaging N gyro samples, unit still; blue LED on
  CalibratingAccelerometers,  ///< averaging N accelerometer samples, unit still; yellow LED blinking
  Gathering,                  ///< integrating samples; blue LED blinking
  Processing,                 ///< gathering finished, the app writes/processes the run folder; LEDs off
  Done,                       ///< result available; LEDs off
  Failed,                     ///< run aborted or failed; red LED blinking (memsnav's addition, not in the report)
};

/// Stable lower-case name ("idle", "communicating", "calibrating_gyro", ...), used in run.json.
std::string_view state_name(State s);

enum class LedMode { off, on, blinking };
/// The three notification LEDs of the test bed (report 5.1).
struct LedPattern {
  LedMode red = LedMode::off;
  LedMode blue = LedMode::off;
  LedMode yellow = LedMode::off;
  bool operator==(const LedPattern&) const = default;
};
/// LED pattern shown in a state.
LedPattern led_pattern(State s);
/// "off" / "on" / "blinking".
std::string_view led_mode_name(LedMode m);
/// Short human description of the LED pattern, e.g. "blue blinking (gathering data)".
std::string led_description(State s);

/// Events a run reacts to (buttons, data, failures); names used in the state log.
enum class Event { SourceReady, Start, Stop, Recalibrate, SampleArrived, SourceExhausted, TargetReached,
                   ProcessingDone, Fail };
std::string_view event_name(Event e);

struct RunConfig {
  std::size_t calibration_points = 50;  ///< N frames per calibration phase (gyro, then accelerometers)
  std::size_t samples = 0;              ///< M frames to gather in total; 0 = until Stop or end of source
  legacy::Params params;                ///< ADC, sensitivities and the legacy threshold
  std::string method = "legacy";        ///< navigator (nav::navigator_names())
  /// Throws std::invalid_argument when calibration_points == 0, params are invalid or the method is
  /// not a navigator name (the message lists the names).
  void validate() const;
  /// The navigator configuration these settings give.
  nav::NavConfig nav_config() const;
};

/// The conversion stage for a source's layout: acc_x, acc_y and gyro_z as counts, V or mV (the run
/// stores the report's counts files, so physical-unit channels are refused). Throws InputError naming
/// `where` (the source) and the missing channel.
nav::ImuConverter converter_for(const Layout& layout, const RunConfig& config, const std::string& where);

/// One calibration (report step 1, cal.txt).
struct Calibration {
  legacy::Bias bias;                   ///< V
  std::size_t points = 0;              ///< N per phase
  std::size_t first_frame = 0;         ///< index (frames since Start, 0-based) of the first gyro frame
  std::int64_t gyro_t0_ns = 0, gyro_t1_ns = 0;    ///< time span of the gyro frames, ns
  std::int64_t accel_t0_ns = 0, accel_t1_ns = 0;  ///< time span of the accelerometer frames, ns
  std::size_t saturated_points = 0;    ///< frames with a saturation flag on a used channel (bias suspect)
};

/// Position in the n frame (x initial forward, y initial right), heading clockwise positive, with the
/// rest of the navigator's state that a live display or telemetry needs (composed over segments like
/// the position; none of it is written to run.json or the legacy files).
struct Position {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_deg = 0.0;
  std::size_t samples = 0;  ///< gathered samples behind this position (all segments)
  double vx_mps = 0.0;      ///< velocity in n, x, m/s (nav::NavState::v_nb_n; 0 while calibrating)
  double vy_mps = 0.0;      ///< velocity in n, y, m/s
  /// Horizontal position covariance in n: xx, xy, yy, m^2. nullopt when the navigator estimates none
  /// (legacy, planar, pdr). Over segments: the covariance held at the segment start plus the segment's
  /// own, turned into n (the segments' errors are taken as independent).
  std::optional<std::array<double, 3>> cov_xy_m2;
  /// The navigator's own still decision for the last sample (its zero-velocity detector, or a still
  /// period it was told of: nav::NavState::still). The run flow's calibration phases are not included.
  bool still = false;
};

/// A stretch of gathering under one calibration.
struct Segment {
  Calibration calibration;
  Position start;                 ///< position/heading held when the segment began
  std::size_t first_sample = 0;   ///< index of its first gathered sample (0-based, over the run)
  std::size_t samples = 0;        ///< gathered samples in the segment
  Position local;                 ///< the navigator's result within the segment (own frame, from 0)
};

/// One gathered sample, as handed to the observer (ADC counts from the conversion stage).
struct GatheredSample {
  std::int64_t t_ns = 0;
  double acc_x_counts = 0.0, acc_y_counts = 0.0, gyro_counts = 0.0;
  std::size_t index = 0;     ///< 0-based over the run
  std::size_t segment = 0;   ///< 0-based
  Position position;         ///< position after this sample
};

/// State-log entry. t_ns: time of the last frame seen (nullopt before any frame).
struct Transition {
  State from = State::Idle;
  State to = State::Idle;
  Event event = Event::SourceReady;
  std::size_t frames = 0;              ///< frames received so far (including before Start)
  std::optional<std::int64_t> t_ns;
  std::string reason;
};

/// Notifications for the app layer (files, console, LEDs). Callbacks must not call back into RunFlow.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_transition(const Transition& /*t*/) {}
  /// Every frame used after Start (calibration and gathering), in order: raw storage.
  virtual void on_frame(const Frame& /*f*/, State /*phase*/) {}
  virtual void on_calibrated(const Calibration& /*c*/) {}
  virtual void on_sample(const GatheredSample& /*s*/) {}
};

class RunFlow {
 public:
  /// `converter` from converter_for() on the source's layout. Throws std::invalid_argument on bad config.
  RunFlow(RunConfig config, nav::ImuConverter converter, RunObserver* observer = nullptr);

  State state() const { return state_; }
  bool finished() const { return state_ == State::Done || state_ == State::Failed; }
  /// True while the run wants frames (Communicating .. Gathering).
  bool wants_frames() const;

  // Events. Each returns true when it was accepted (changed something), false when ignored in the
  // current state (documented per state in docs/run.md).
  bool source_ready();               ///< Idle -> Communicating
  bool start();                      ///< Communicating -> CalibratingGyro
  /// Gathering/recalibration -> Processing; before any gathering -> Failed. `reason` says what stopped
  /// the run ("stop button", "stop requested" for SIGINT/SIGTERM, "duration", ...) and is the
  /// transition's reason (with "during recalibration ..." or the failure appended).
  bool stop(const std::string& reason = "stop button");
  bool recalibrate();                ///< Gathering or calibrating -> CalibratingGyro (see file comment)
  /// SampleArrived. Frames before Start are counted and dropped. Throws std::invalid_argument when
  /// times do not strictly increase (sources check this with file/line first).
  bool sample(const Frame& f);
  bool source_exhausted();           ///< end of data: like Stop, or Failed before any gathering
  bool processing_done();            ///< Processing -> Done
  bool fail(const std::string& reason);  ///< any unfinished state -> Failed

  /// Position so far (all segments composed).
  Position position() const;
  const std::vector<Segment>& segments() const { return segments_; }
  /// Calibrations done so far (the first one is cal.txt's).
  const std::vector<Calibration>& calibrations() const { return calibrations_; }
  const std::vector<Transition>& log() const { return log_; }
  const RunConfig& config() const { return cfg_; }
  const nav::ImuConverter& converter() const { return conv_; }
  /// The navigator integrating the current segment.
  const nav::Navigator& navigator() const { return *nav_; }
  std::size_t frames_received() const { return frames_; }
  std::size_t frames_before_start() const { return dropped_before_start_; }
  std::size_t samples_gathered() const { return gathered_; }
  /// Why the run failed (empty unless Failed).
  const std::string& failure() const { return failure_; }
  /// Calibration progress (frames averaged in the current phase).
  std::size_t calibration_count() const { return cal_n_; }

 private:
  void go(State to, Event e, std::string reason = {});
  void begin_calibration();
  void finish_segment();
  Position compose(const Position& local) const;
  Position local() const;
  void end_gathering(Event e, const std::string& why);

  RunConfig cfg_;
  nav::ImuConverter conv_;
  RunObserver* obs_;
  std::unique_ptr<nav::Navigator> nav_;
  bool integrating_ = false;  // a segment is open (the navigator was reset with its calibration)
  nav::ImuSample imu_;
  State state_ = State::Idle;
  std::vector<Transition> log_;
  std::vector<Calibration> calibrations_;
  std::vector<Segment> segments_;
  Calibration cal_{};
  Position held_{};       // position at the start of the current segment
  double sum_g_ = 0.0, sum_x_ = 0.0, sum_y_ = 0.0;  // counts sums of the current calibration phase
  std::size_t cal_n_ = 0;
  std::size_t frames_ = 0;
  std::size_t used_ = 0;  // frames used since Start
  std::size_t dropped_before_start_ = 0;
  std::size_t gathered_ = 0;
  std::optional<std::int64_t> last_t_ns_;
  std::string failure_;
};

}  // namespace memsnav::run
