// run::RunFlow: transitions, LED patterns, calibration, gathering, Stop, Recalibrate, failures.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/nav/planar_ekf.hpp"
#include "memsnav/run/run_flow.hpp"

using namespace memsnav;
using run::LedMode;
using run::State;

namespace {

Layout tb_layout() {
  Layout l;
  l.channels = {{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}};
  return l;
}

Frame frame(std::int64_t i, double ax, double ay, double g) {
  Frame f;
  f.t_ns = i * 165'000'000;
  f.value[0] = ax;
  f.value[1] = ay;
  f.value[2] = g;
  return f;
}

struct Recorder : run::RunObserver {
  std::vector<run::Transition> transitions;
  std::vector<State> frame_phases;
  std::vector<run::Calibration> cals;
  std::vector<run::GatheredSample> samples;
  void on_transition(const run::Transition& t) override { transitions.push_back(t); }
  void on_frame(const Frame&, State s) override { frame_phases.push_back(s); }
  void on_calibrated(const run::Calibration& c) override { cals.push_back(c); }
  void on_sample(const run::GatheredSample& s) override { samples.push_back(s); }
};

run::RunConfig cfg(std::size_t n, std::size_t m, std::string method = "legacy") {
  run::RunConfig c;
  c.calibration_points = n;
  c.samples = m;
  c.method = std::move(method);
  return c;
}

nav::ImuConverter map() { return run::converter_for(tb_layout(), run::RunConfig{}, "test"); }

// Source ready, Start, then `frames` still frames at the 512-count bias (frames 0 .. frames - 1: the
// calibrations first, 2 N frames, then gathered samples). Returns the next frame index.
std::int64_t start_still(run::RunFlow& flow, std::int64_t frames) {
  flow.source_ready();
  flow.start();
  for (std::int64_t i = 0; i < frames; ++i) flow.sample(frame(i, 512, 512, 512));
  return frames;
}

// Segment 1 of the two-segment tests: calibrate on one frame, then turn in place clockwise. 12.5
// mV/(deg/s) and 4.8876 mV/count: 100 counts above bias are 39.1 deg/s; 15 samples turn close to 90 deg
// (the exact heading is returned). Returns the next frame index.
std::int64_t calibrate_and_turn(run::RunFlow& flow, double& heading_deg) {
  flow.source_ready();
  flow.start();
  std::int64_t i = 0;
  flow.sample(frame(i++, 512, 512, 512));
  flow.sample(frame(i++, 512, 512, 512));
  for (int k = 0; k < 15; ++k) flow.sample(frame(i++, 512, 512, 612));
  flow.sample(frame(i++, 512, 512, 512));
  heading_deg = flow.position().heading_deg;
  return i;
}

// Segment 2: after a recalibration (two still frames), a forward push of 20 counts on acc x.
void push_forward(run::RunFlow& flow, std::int64_t i) {
  flow.sample(frame(i++, 512, 512, 512));
  flow.sample(frame(i++, 512, 512, 512));
  for (int k = 0; k < 6; ++k) flow.sample(frame(i++, 532, 512, 512));
}

}  // namespace

TEST(RunFlowLeds, EachStateShowsTheReportsLed) {
  // Report 5.1: red = communicating, blue on = calibrating gyro, yellow blinking = calibrating
  // accelerometers, blue blinking = gathering data.
  EXPECT_EQ(run::led_pattern(State::Communicating), (run::LedPattern{LedMode::on, LedMode::off, LedMode::off}));
  EXPECT_EQ(run::led_pattern(State::CalibratingGyro), (run::LedPattern{LedMode::off, LedMode::on, LedMode::off}));
  EXPECT_EQ(run::led_pattern(State::CalibratingAccelerometers),
            (run::LedPattern{LedMode::off, LedMode::off, LedMode::blinking}));
  EXPECT_EQ(run::led_pattern(State::Gathering), (run::LedPattern{LedMode::off, LedMode::blinking, LedMode::off}));
  EXPECT_EQ(run::led_pattern(State::Idle), run::LedPattern{});
  EXPECT_EQ(run::led_pattern(State::Done), run::LedPattern{});
  EXPECT_EQ(run::led_pattern(State::Failed).red, LedMode::blinking);
  EXPECT_EQ(run::state_name(State::CalibratingAccelerometers), "calibrating_accelerometers");
  EXPECT_NE(run::led_description(State::Gathering).find("blue blinking"), std::string::npos);
}

TEST(RunFlow, FullFlowCalibratesGyroThenAccelerometersThenGathers) {
  Recorder rec;
  run::RunFlow flow(cfg(3, 4), map(), &rec);
  EXPECT_EQ(flow.state(), State::Idle);
  EXPECT_FALSE(flow.start());  // no source yet
  EXPECT_TRUE(flow.source_ready());
  EXPECT_EQ(flow.state(), State::Communicating);
  // Frames before Start are dropped.
  flow.sample(frame(0, 900, 900, 900));
  EXPECT_EQ(flow.frames_before_start(), 1U);
  EXPECT_TRUE(flow.start());
  EXPECT_EQ(flow.state(), State::CalibratingGyro);
  // Gyro phase: only the gyro channel matters (accelerometer values here are junk on purpose).
  for (int i = 1; i <= 3; ++i) flow.sample(frame(i, 1000, 10, 510 + i));  // mean 512
  EXPECT_EQ(flow.state(), State::CalibratingAccelerometers);
  // Accelerometer phase: the next N frames.
  for (int i = 4; i <= 6; ++i) flow.sample(frame(i, 520, 500, 700));
  EXPECT_EQ(flow.state(), State::Gathering);
  ASSERT_EQ(rec.cals.size(), 1U);
  const double vpc = 5.0 / 1023.0;
  EXPECT_DOUBLE_EQ(rec.cals[0].bias.gyro_V, 512 * vpc);
  EXPECT_DOUBLE_EQ(rec.cals[0].bias.acc_x_V, 520 * vpc);
  EXPECT_DOUBLE_EQ(rec.cals[0].bias.acc_y_V, 500 * vpc);
  EXPECT_EQ(rec.cals[0].first_frame, 0U);
  EXPECT_EQ(rec.cals[0].gyro_t0_ns, 165'000'000);
  EXPECT_EQ(rec.cals[0].accel_t1_ns, 6 * 165'000'000);
  // Gather M = 4 frames, then Processing by itself.
  for (int i = 7; i <= 10; ++i) {
    EXPECT_EQ(flow.state(), State::Gathering);
    flow.sample(frame(i, 530, 500, 512));
  }
  EXPECT_EQ(flow.state(), State::Processing);
  EXPECT_FALSE(flow.wants_frames());
  EXPECT_FALSE(flow.sample(frame(11, 530, 500, 512)));  // ignored after gathering
  EXPECT_EQ(flow.samples_gathered(), 4U);
  ASSERT_EQ(rec.samples.size(), 4U);
  EXPECT_EQ(rec.frame_phases.size(), 10U);  // 3 + 3 + 4, not the dropped one nor the ignored one
  EXPECT_EQ(rec.frame_phases[0], State::CalibratingGyro);
  EXPECT_EQ(rec.frame_phases[3], State::CalibratingAccelerometers);
  EXPECT_EQ(rec.frame_phases[9], State::Gathering);
  // Forward acceleration of 10 counts above bias: X grows, Y stays 0, no rotation.
  const auto p = flow.position();
  EXPECT_GT(p.x_m, 0.0);
  EXPECT_DOUBLE_EQ(p.y_m, 0.0);
  EXPECT_DOUBLE_EQ(p.heading_deg, 0.0);
  EXPECT_EQ(p.samples, 4U);
  // Same numbers as the legacy pipeline on the gathered samples alone.
  legacy::Integrator ref(legacy::Params{}, rec.cals[0].bias);
  for (int i = 7; i <= 10; ++i) ref.push(i * 165'000'000, 530, 500, 512);
  EXPECT_DOUBLE_EQ(p.x_m, ref.result().x_m);
  EXPECT_DOUBLE_EQ(rec.samples.back().position.x_m, p.x_m);
  EXPECT_TRUE(flow.processing_done());
  EXPECT_EQ(flow.state(), State::Done);
  // Transition log: idle->communicating->gyro->accel->gathering->processing->done.
  std::vector<State> to;
  for (const auto& t : rec.transitions) to.push_back(t.to);
  EXPECT_EQ(to, (std::vector<State>{State::Communicating, State::CalibratingGyro, State::CalibratingAccelerometers,
                                    State::Gathering, State::Processing, State::Done}));
  EXPECT_EQ(rec.transitions[4].event, run::Event::TargetReached);
  EXPECT_EQ(flow.log().size(), rec.transitions.size());
}

TEST(RunFlow, StopDuringGatheringProcessesWhatWasGathered) {
  run::RunFlow flow(cfg(2, 0), map());
  start_still(flow, 4);
  ASSERT_EQ(flow.state(), State::Gathering);
  for (int i = 4; i < 9; ++i) flow.sample(frame(i, 512, 512, 512));
  EXPECT_EQ(flow.state(), State::Gathering);  // M = 0: no target
  EXPECT_TRUE(flow.stop());
  EXPECT_EQ(flow.state(), State::Processing);
  EXPECT_EQ(flow.log().back().event, run::Event::Stop);
  EXPECT_EQ(flow.position().samples, 5U);
  EXPECT_FALSE(flow.stop());  // second stop ignored
}

TEST(RunFlow, StopTransitionCarriesTheReasonGiven) {
  run::RunFlow flow(cfg(2, 0), map());
  start_still(flow, 6);
  ASSERT_EQ(flow.state(), State::Gathering);
  EXPECT_TRUE(flow.stop("duration"));
  EXPECT_EQ(flow.log().back().reason, "duration");
  run::RunFlow early(cfg(5, 0), map());
  early.source_ready();
  EXPECT_TRUE(early.stop("stop requested"));
  EXPECT_EQ(early.state(), State::Failed);
  EXPECT_NE(early.log().back().reason.find("stop requested"), std::string::npos) << early.log().back().reason;
  EXPECT_NE(early.failure().find("nothing gathered"), std::string::npos);
}

TEST(RunFlow, EndOfSourceActsAsStopWhileGathering) {
  run::RunFlow flow(cfg(1, 100), map());
  start_still(flow, 5);
  EXPECT_TRUE(flow.source_exhausted());
  EXPECT_EQ(flow.state(), State::Processing);
  EXPECT_EQ(flow.samples_gathered(), 3U);
}

TEST(RunFlow, SourceEndingDuringCalibrationFails) {
  run::RunFlow flow(cfg(50, 0), map());
  start_still(flow, 60);
  EXPECT_EQ(flow.state(), State::CalibratingAccelerometers);
  flow.source_exhausted();
  EXPECT_EQ(flow.state(), State::Failed);
  EXPECT_NE(flow.failure().find("accelerometer calibration after 10 of 50"), std::string::npos) << flow.failure();
  EXPECT_EQ(run::led_pattern(flow.state()).red, LedMode::blinking);
}

TEST(RunFlow, StopBeforeStartOrDuringFirstCalibrationFails) {
  run::RunFlow a(cfg(5, 0), map());
  a.source_ready();
  EXPECT_TRUE(a.stop());
  EXPECT_EQ(a.state(), State::Failed);
  run::RunFlow b(cfg(5, 0), map());
  b.source_ready();
  b.start();
  b.sample(frame(0, 512, 512, 512));
  b.stop();
  EXPECT_EQ(b.state(), State::Failed);
  EXPECT_NE(b.failure().find("nothing gathered"), std::string::npos);
}

TEST(RunFlow, RecalibrateHoldsPositionZeroesVelocityAndUsesNewBias) {
  Recorder rec;
  run::RunFlow flow(cfg(2, 0), map(), &rec);
  std::int64_t i = start_still(flow, 4);
  // Accelerate forward (10 counts above the 512 bias) for 5 samples.
  for (int k = 0; k < 5; ++k, ++i) flow.sample(frame(i, 522, 512, 512));
  const run::Position before = flow.position();
  EXPECT_GT(before.x_m, 0.0);
  EXPECT_TRUE(flow.recalibrate());
  EXPECT_EQ(flow.state(), State::CalibratingGyro);
  EXPECT_EQ(run::led_pattern(flow.state()).blue, LedMode::on);
  // Position is held during the recalibration.
  EXPECT_DOUBLE_EQ(flow.position().x_m, before.x_m);
  // New calibration: the bias moved to 522 counts on acc_x (what the unit reads while still now).
  for (int k = 0; k < 2; ++k, ++i) flow.sample(frame(i, 522, 512, 512));
  EXPECT_EQ(flow.state(), State::CalibratingAccelerometers);
  for (int k = 0; k < 2; ++k, ++i) flow.sample(frame(i, 522, 512, 512));
  EXPECT_EQ(flow.state(), State::Gathering);
  ASSERT_EQ(rec.cals.size(), 2U);
  EXPECT_DOUBLE_EQ(rec.cals[1].bias.acc_x_V, 522 * 5.0 / 1023.0);
  EXPECT_EQ(rec.cals[1].first_frame, 9U);
  // Still at the new bias: with velocity zeroed nothing moves any more.
  for (int k = 0; k < 6; ++k, ++i) flow.sample(frame(i, 522, 512, 512));
  EXPECT_NEAR(flow.position().x_m, before.x_m, 1e-12);
  EXPECT_EQ(flow.position().samples, 11U);
  flow.stop();
  ASSERT_EQ(flow.segments().size(), 2U);
  EXPECT_EQ(flow.segments()[1].first_sample, 5U);
  EXPECT_EQ(flow.segments()[1].samples, 6U);
  EXPECT_DOUBLE_EQ(flow.segments()[1].start.x_m, before.x_m);
  // Without recalibration the old velocity would have carried on.
  run::RunFlow ref(cfg(2, 0), map());
  std::int64_t j = start_still(ref, 4);
  for (int k = 0; k < 5; ++k, ++j) ref.sample(frame(j, 522, 512, 512));
  for (int k = 0; k < 6; ++k, ++j) ref.sample(frame(j + 4, 512, 512, 512));
  EXPECT_GT(ref.position().x_m, before.x_m + 0.1);
}

TEST(RunFlow, SegmentsComposeWithTheHeadingHeld) {
  // Segment 1: turn 90 deg clockwise in place; segment 2: move forward -> along +y (initial right).
  run::RunFlow flow(cfg(1, 0), map());
  double g = 0.0;
  const std::int64_t i = calibrate_and_turn(flow, g);
  EXPECT_GT(g, 80.0);
  EXPECT_TRUE(flow.recalibrate());
  push_forward(flow, i);
  const auto p = flow.position();  // composed
  EXPECT_GT(std::hypot(p.x_m, p.y_m), 0.05);
  // The displacement of segment 2 points along the held heading g.
  EXPECT_NEAR(std::atan2(p.y_m, p.x_m) * 180.0 / units::kPi, g, 1e-6);
  EXPECT_DOUBLE_EQ(p.heading_deg, g);
}

TEST(RunFlow, RecalibrateDuringCalibrationRestartsIt) {
  run::RunFlow flow(cfg(3, 0), map());
  flow.source_ready();
  flow.start();
  flow.sample(frame(0, 512, 512, 900));
  flow.sample(frame(1, 512, 512, 900));
  EXPECT_TRUE(flow.recalibrate());
  EXPECT_EQ(flow.calibration_count(), 0U);
  for (int i = 2; i < 8; ++i) flow.sample(frame(i, 512, 512, 512));
  ASSERT_EQ(flow.calibrations().size(), 1U);
  EXPECT_DOUBLE_EQ(flow.calibrations()[0].bias.gyro_V, 512 * 5.0 / 1023.0);  // the 900s were discarded
  EXPECT_FALSE(run::RunFlow(cfg(3, 0), map()).recalibrate());  // idle: ignored
}

TEST(RunFlow, StopOrEndDuringRecalibrationKeepsEarlierSegments) {
  run::RunFlow flow(cfg(1, 0), map());
  flow.source_ready();
  flow.start();
  for (int i = 0; i < 5; ++i) flow.sample(frame(i, 522, 512, 512));
  flow.recalibrate();
  flow.sample(frame(5, 512, 512, 512));
  EXPECT_TRUE(flow.source_exhausted());
  EXPECT_EQ(flow.state(), State::Processing);
  EXPECT_EQ(flow.samples_gathered(), 3U);
}

TEST(RunFlow, FailFromAnyUnfinishedState) {
  run::RunFlow flow(cfg(1, 0), map());
  flow.source_ready();
  flow.start();
  EXPECT_TRUE(flow.fail("aborted"));
  EXPECT_EQ(flow.state(), State::Failed);
  EXPECT_EQ(flow.failure(), "aborted");
  EXPECT_FALSE(flow.fail("again"));
  EXPECT_FALSE(flow.processing_done());
}

TEST(RunFlow, NonIncreasingTimesThrow) {
  run::RunFlow flow(cfg(2, 0), map());
  flow.source_ready();
  flow.start();
  flow.sample(frame(3, 512, 512, 512));
  EXPECT_THROW(flow.sample(frame(3, 512, 512, 512)), std::invalid_argument);
  EXPECT_THROW(flow.sample(frame(2, 512, 512, 512)), std::invalid_argument);
}

TEST(RunFlow, SaturatedCalibrationFramesAreCounted) {
  run::RunFlow flow(cfg(2, 0), map());
  flow.source_ready();
  flow.start();
  Frame f = frame(0, 512, 512, 1023);
  f.saturated = 1U << 2;
  flow.sample(f);
  flow.sample(frame(1, 512, 512, 512));
  flow.sample(frame(2, 512, 512, 512));
  flow.sample(frame(3, 512, 512, 512));
  ASSERT_EQ(flow.calibrations().size(), 1U);
  EXPECT_EQ(flow.calibrations()[0].saturated_points, 1U);
}

TEST(RunChannels, MapsCountsVoltsAndMillivoltsAndNamesWhatIsMissing) {
  Layout l;
  l.channels = {{"t_dummy_counts", Unit::counts}, {"acc_x_V", Unit::V}, {"acc_y_mV", Unit::mV}, {"gyro_z_counts", Unit::counts}};
  const auto m = run::converter_for(l, run::RunConfig{}, "src");
  EXPECT_EQ(m.channel(0), 1U);
  EXPECT_EQ(m.channel(1), 2U);
  EXPECT_EQ(m.channel(5), 3U);
  Frame f;
  f.value[1] = 2.5;
  f.value[2] = 2500.0;
  f.value[3] = 512.0;
  const auto s = m.convert(f);
  EXPECT_NEAR(s.acc_counts.x(), 2.5 / (5.0 / 1023.0), 1e-9);
  EXPECT_NEAR(s.acc_counts.y(), 2.5 / (5.0 / 1023.0), 1e-9);
  EXPECT_DOUBLE_EQ(s.gyro_counts.z(), 512.0);
  // The run stores the report's counts files: a gyro in deg/s is refused, naming what is missing.
  Layout bad;
  bad.channels = {{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_dps", Unit::dps}};
  try {
    run::converter_for(bad, run::RunConfig{}, "rec.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "rec.csv");
    EXPECT_EQ(e.field(), "gyro_z_counts");
    EXPECT_NE(std::string(e.what()).find("gyro_z_dps"), std::string::npos);
  }
}

TEST(RunConfig, UnknownMethodIsRejectedListingTheNavigators) {
  run::RunConfig c;
  c.method = "nosuch";
  try {
    run::RunFlow flow(c, map());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nosuch"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("legacy, planar"), std::string::npos);
  }
}

TEST(RunFlow, PlanarMethodIntegratesTheSameFlow) {
  // Same flow as the legacy test above, the planar navigator: a constant forward push gives
  // x = a t^2 / 2 with the trapezoidal rule exactly, no y, no heading.
  run::RunFlow flow(cfg(3, 5, "planar"), map());
  start_still(flow, 6);
  ASSERT_EQ(flow.state(), State::Gathering);
  for (int i = 6; i < 11; ++i) flow.sample(frame(i, 522, 512, 512));
  EXPECT_EQ(flow.state(), State::Processing);
  EXPECT_EQ(flow.navigator().name(), "planar");
  const double a = 10 * 5.0 / 1023.0 * 9.80665, t = 4 * 0.165;
  EXPECT_NEAR(flow.position().x_m, 0.5 * a * t * t, 1e-12);
  EXPECT_DOUBLE_EQ(flow.position().y_m, 0.0);
  EXPECT_DOUBLE_EQ(flow.position().heading_deg, 0.0);
}

TEST(RunFlow, PositionCarriesTheNavigatorsVelocityAndNoCovarianceWithoutAFilter) {
  run::RunFlow flow(cfg(3, 5, "planar"), map());
  start_still(flow, 6);
  for (int i = 6; i < 10; ++i) flow.sample(frame(i, 522, 512, 512));
  ASSERT_EQ(flow.state(), State::Gathering);
  const auto st = flow.navigator().state();
  const auto p = flow.position();
  EXPECT_GT(p.vx_mps, 0.1);  // a constant forward push, m/s
  EXPECT_DOUBLE_EQ(p.vx_mps, st.v_nb_n.x());
  EXPECT_DOUBLE_EQ(p.vy_mps, st.v_nb_n.y());
  EXPECT_FALSE(p.cov_xy_m2.has_value()) << "planar has no covariance: not estimated";
  EXPECT_EQ(p.still, st.still);
}

TEST(RunFlow, PositionCarriesTheFiltersCovarianceAndStillDecision) {
  run::RunFlow flow(cfg(3, 0, "planar-ekf"), map());
  std::int64_t i = start_still(flow, 6);
  ASSERT_EQ(flow.state(), State::Gathering);
  bool seen_still = false, seen_moving = false;
  for (int k = 0; k < 40; ++k, ++i) {
    flow.sample(k < 20 ? frame(i, 512, 512, 512) : frame(i, 530 + 10 * (k % 3), 512, 512));
    const auto st = flow.navigator().state();
    const auto p = flow.position();
    ASSERT_TRUE(st.P.has_value());
    ASSERT_TRUE(p.cov_xy_m2.has_value());
    const auto& [xx, xy, yy] = *p.cov_xy_m2;
    // One segment from heading 0: the filter's own position block, unrotated.
    EXPECT_DOUBLE_EQ(xx, (*st.P)(0, 0));
    EXPECT_DOUBLE_EQ(yy, (*st.P)(1, 1));
    EXPECT_NEAR(xy, (*st.P)(0, 1), 1e-18);
    EXPECT_GE(xx * yy - xy * xy, 0.0);
    EXPECT_EQ(p.still, st.still);
    EXPECT_DOUBLE_EQ(p.vx_mps, st.v_nb_n.x());
    seen_still = seen_still || p.still;
    seen_moving = seen_moving || !p.still;
  }
  EXPECT_TRUE(seen_still) << "the filter's detector sees the unit at rest";
  EXPECT_TRUE(seen_moving);
  const auto end = flow.position();
  ASSERT_TRUE(end.cov_xy_m2.has_value());
  EXPECT_GT((*end.cov_xy_m2)[0], 0.0);
}

TEST(RunFlow, RecalibrationHoldsTheUnitStillAndTurnsTheVelocity) {
  // The two segments of SegmentsComposeWithTheHeadingHeld; here the velocity (legacy navigator).
  run::RunFlow flow(cfg(1, 0), map());
  double g = 0.0;
  const std::int64_t i = calibrate_and_turn(flow, g);
  ASSERT_TRUE(flow.recalibrate());
  const auto held = flow.position();
  EXPECT_EQ(held.vx_mps, 0.0) << "recalibrating: velocity zeroed";
  EXPECT_EQ(held.vy_mps, 0.0);
  EXPECT_TRUE(held.still);
  EXPECT_FALSE(held.cov_xy_m2.has_value());
  push_forward(flow, i);
  const auto p = flow.position();
  ASSERT_GT(std::hypot(p.vx_mps, p.vy_mps), 0.05);
  EXPECT_NEAR(std::atan2(p.vy_mps, p.vx_mps) * 180.0 / units::kPi, g, 1e-6)
      << "segment-local forward velocity points along the held heading in n";
}

TEST(RunConfig, ZeroPointsIsRejected) {
  EXPECT_THROW(run::RunFlow(cfg(0, 0), map()), std::invalid_argument);
}

// The filters of the run flow (record, run, process on the test bed) find stops with the detector in
// counts of the run's ADC: one count of the front end as the noise sigmas, not the foot-mounted
// defaults (sigma 0 = from the noise densities, about 20 times below a count at 6 Hz).
TEST(RunFlow, NavigatorConfigurationHasTheDetectorInAdcCounts) {
  run::RunConfig rc;
  rc.params.adc_bits = 10;
  rc.params.vref_V = 5.0;
  const nav::NavConfig c = rc.nav_config();
  const nav::DetectorConfig d = nav::planar::adc_planar_detector(c.front_end);
  EXPECT_EQ(c.detector.kind, d.kind);
  EXPECT_EQ(c.detector.window, d.window);
  EXPECT_DOUBLE_EQ(c.detector.threshold, d.threshold);
  EXPECT_DOUBLE_EQ(c.detector.sigma_a_mps2, c.front_end.volts_per_count() / c.front_end.acc_sf_V_per_g.x() * 9.80665);
  EXPECT_DOUBLE_EQ(c.detector.sigma_w_radps, d.sigma_w_radps);
  EXPECT_GT(c.detector.sigma_a_mps2, 0.04);  // 4.9 mg on the report's 10-bit ADC at 1000 mV/g
}
