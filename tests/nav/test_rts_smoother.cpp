// The fixed-interval RTS smoother of the 15-state filter (nav/rts_smoother.hpp): on seeded simulated
// stop-and-go runs with zero-velocity updates the smoothed track is closer to the truth than the
// filtered one; without updates it equals the filtered track; it ends on the filter's last state; and
// the navigator and the navigate job offer it only where it applies.
//
// The simulation is the one of test_eskf.cpp in a smaller form: truth is the strapdown of perfect
// increments of a foot-like motion (0.5 s still, 0.6 s swing with random sinusoidal acceleration and
// rotation); the IMU adds random-walk biases and white noise of the ImuNoise densities; the filter
// starts from the truth plus an error drawn from P0; the ZUPT measures the true velocity plus noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>

#include "cli_run.hpp"
#include "memsnav/app/evaluate.hpp"
#include "memsnav/app/navigate.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/io/nav_config.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/nav/eskf.hpp"
#include "memsnav/nav/ins_navigator.hpp"
#include "memsnav/nav/rts_smoother.hpp"
#include "scratch.hpp"

using namespace memsnav;
using namespace memsnav::nav::ins;

namespace rts_sim {

using memsnav::units::kPi;
using memsnav::units::kStandardGravity;

struct Result {
  std::vector<Eigen::Vector3d> p_true, p_filtered, v_true, v_filtered;
  std::vector<NominalState> smoothed;
  InsState last;
};

// One seeded run; ZUPT at every still sample when zupt is set; the smoother fed as InsNavigator does.
Result run(std::uint64_t seed, double seconds, bool zupt) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  nav::ImuNoise noise;
  noise.accelerometer_noise_density = 2.0e-3;
  noise.accelerometer_random_walk = 2.0e-4;
  noise.gyroscope_noise_density = 2.0e-4;
  noise.gyroscope_random_walk = 2.0e-5;
  const double rate = 100.0, dt = 1.0 / rate, zupt_sigma = 0.01;
  InitialSigmas s0;
  const ErrorCov P0 = initial_covariance(s0);
  InsState truth;
  truth.q_nb = quaternion_from_euler(0.05 * u(rng), 0.05 * u(rng), kPi * u(rng));
  ErrorVector z0;
  for (int i = 0; i < kStates; ++i) z0[i] = n01(rng);
  const ErrorVector e0 = ErrorCov(P0.llt().matrixL()) * z0;
  truth.b_a = e0.segment<3>(kAccBias);
  truth.b_g = e0.segment<3>(kGyroBias);
  InsState est = truth;
  est.p_nb_n -= e0.segment<3>(kPos);
  est.v_nb_n -= e0.segment<3>(kVel);
  est.q_nb = (rotation_vector_to_quaternion(-e0.segment<3>(kAtt)) * truth.q_nb).normalized();
  est.b_a.setZero();
  est.b_g.setZero();
  est.P = P0;
  Eskf f(noise, kStandardGravity);
  f.initialize(est);
  RtsSmoother rts;
  IncrementBuilder truth_inc;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  Eigen::Vector3d amp_a = zero, amp_w = zero, w_prev = zero, f_prev = zero;
  const double still_s = 0.5, swing_s = 0.6, cycle = still_s + swing_s;
  Result out;
  const auto n = static_cast<int>(seconds * rate);
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    const double tau = std::fmod(t, cycle);
    const bool still = tau < still_s;
    if (tau < dt) {
      amp_a = Eigen::Vector3d(3.0 * u(rng), 3.0 * u(rng), 1.0 * u(rng));
      amp_w = Eigen::Vector3d(2.0 * u(rng), 3.0 * u(rng), 1.0 * u(rng));
    }
    const double ph = still ? 0.0 : std::sin(2.0 * kPi * (tau - still_s) / swing_s);
    const Eigen::Vector3d w_true = amp_w * ph;
    const Eigen::Vector3d f_true = truth.q_nb.conjugate() * (amp_a * ph - gravity_n(kStandardGravity));
    nav::ImuSample perfect;
    perfect.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    perfect.w_ib_b = w_true;
    perfect.f_ib_b = f_true;
    const auto inc = truth_inc.push(perfect, zero, zero);
    nav::ImuSample meas = perfect;
    if (inc) {
      const Eigen::Vector3d dth = 0.5 * (w_prev + w_true) * dt, dv = 0.5 * (f_prev + f_true) * dt;
      strapdown_step(truth, *inc, kStandardGravity);
      const Eigen::Vector3d ng(n01(rng), n01(rng), n01(rng)), na(n01(rng), n01(rng), n01(rng));
      meas.dtheta_b = dth + truth.b_g * dt + ng * noise.gyroscope_noise_density * std::sqrt(dt);
      meas.dv_b = dv + truth.b_a * dt + na * noise.accelerometer_noise_density * std::sqrt(dt);
      for (int i = 0; i < 3; ++i) {
        truth.b_a[i] += noise.accelerometer_random_walk * std::sqrt(dt) * n01(rng);
        truth.b_g[i] += noise.gyroscope_random_walk * std::sqrt(dt) * n01(rng);
      }
    }
    w_prev = w_true;
    f_prev = f_true;
    rts.corrected(f.state());
    if (f.propagate(meas)) rts.predicted(f.last_transition(), f.state());
    if (zupt && still && k > 0) {
      Update z = zupt_update(f.state(), zupt_sigma);
      z.r.head<3>() += truth.v_nb_n + zupt_sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      f.update(z);
    }
    if (k > 0) {
      out.p_true.push_back(truth.p_nb_n);
      out.p_filtered.push_back(f.state().p_nb_n);
      out.v_true.push_back(truth.v_nb_n);
      out.v_filtered.push_back(f.state().v_nb_n);
    }
  }
  out.last = f.state();
  out.smoothed = rts.smooth(f.state());
  return out;
}

double rms(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / static_cast<double>(a.size()));
}

const std::filesystem::path kPyShoe = std::filesystem::path(MEMSNAV_SHARED_DATA_DIR) / "pyshoe-vicon";

// A device-like source (it waits for frames: PollingSource) replaying a file.
class DeviceReplay final : public PollingSource {
 public:
  explicit DeviceReplay(std::unique_ptr<Source> inner) : inner_(std::move(inner)) {}
  const Layout& layout() const override { return inner_->layout(); }
  const RecordingInfo& info() const override { return inner_->info(); }
  PollStatus poll(Frame& out, std::chrono::nanoseconds) override {
    if (!inner_->next(out)) return PollStatus::end;
    stamp(out);
    return PollStatus::frame;
  }

 private:
  std::unique_ptr<Source> inner_;
};

}  // namespace rts_sim

TEST(RtsSmoother, SmoothedTrackIsCloserToTheTruthThanTheFilteredOne) {
  // Velocity is what the stances observe: the smoother carries each stance's update back through the
  // swing before it. Position keeps the unobservable drift both share (the integral of the velocity
  // errors between stances), so it improves less.
  double p_filtered = 0.0, p_smoothed = 0.0;
  const int runs = 12;
  for (int r = 0; r < runs; ++r) {
    const rts_sim::Result res = rts_sim::run(4100 + static_cast<std::uint64_t>(r), 20.0, true);
    // Node 0 is the start state (before the first propagation); node k + 1 is sample k's posterior.
    ASSERT_EQ(res.smoothed.size(), res.p_true.size() + 1);
    std::vector<Eigen::Vector3d> ps, vs;
    for (std::size_t i = 1; i < res.smoothed.size(); ++i) {
      ps.push_back(res.smoothed[i].p_nb_n);
      vs.push_back(res.smoothed[i].v_nb_n);
    }
    const double vf = rts_sim::rms(res.v_true, res.v_filtered), vsm = rts_sim::rms(res.v_true, vs);
    EXPECT_LT(vsm, 0.75 * vf) << "run " << r << ": rms velocity error filtered " << vf << " m/s, smoothed " << vsm;
    p_filtered += rts_sim::rms(res.p_true, res.p_filtered);
    p_smoothed += rts_sim::rms(res.p_true, ps);
  }
  EXPECT_LT(p_smoothed, 0.97 * p_filtered) << "mean rms position error: filtered " << p_filtered / runs
                                           << " m, smoothed " << p_smoothed / runs << " m";
}

TEST(RtsSmoother, WithoutUpdatesTheSmoothedTrackIsTheFilteredOne) {
  const rts_sim::Result res = rts_sim::run(77, 3.0, false);
  ASSERT_EQ(res.smoothed.size(), res.p_filtered.size() + 1);
  double worst = 0.0;
  for (std::size_t i = 0; i < res.p_filtered.size(); ++i)
    worst = std::max(worst, (res.smoothed[i + 1].p_nb_n - res.p_filtered[i]).norm());
  EXPECT_LT(worst, 1e-12);
}

TEST(RtsSmoother, EndsOnTheFiltersLastState) {
  const rts_sim::Result res = rts_sim::run(5, 5.0, true);
  const NominalState& e = res.smoothed.back();
  EXPECT_EQ(e.p_nb_n, res.last.p_nb_n);
  EXPECT_EQ(e.v_nb_n, res.last.v_nb_n);
  EXPECT_EQ(e.t_ns, res.last.t_ns);
}

TEST(RtsSmoother, DifferenceAndInjectionAreInverse) {
  NominalState a;
  a.p_nb_n = {1.0, -2.0, 0.5};
  a.v_nb_n = {0.3, 0.1, -0.2};
  a.q_nb = quaternion_from_euler(0.1, -0.2, 2.0);
  a.b_a = {0.01, 0.02, -0.03};
  a.b_g = {1e-3, -2e-3, 5e-4};
  ErrorVector d;
  for (int i = 0; i < kStates; ++i) d[i] = 1e-3 * (i + 1) * (i % 2 == 0 ? 1.0 : -1.0);
  const ErrorVector back = state_difference(a, add_error(a, d));
  EXPECT_LT((back - d).norm(), 1e-12);
}

TEST(RtsSmoother, RefusesAPredictionWithoutAPosterior) {
  RtsSmoother rts;
  InsState x;
  EXPECT_THROW(rts.predicted(ErrorCov::Identity(), x), std::logic_error);
  rts.corrected(x);
  rts.predicted(ErrorCov::Identity(), x);
  EXPECT_THROW(rts.predicted(ErrorCov::Identity(), x), std::logic_error);
  x.P = -ErrorCov::Identity();
  rts.corrected(x);
  EXPECT_THROW(rts.predicted(ErrorCov::Identity(), x), std::invalid_argument);
  EXPECT_EQ(rts.size(), 2U);
}

TEST(RtsSmoother, NavigatorOffersItOnlyWhenConfigured) {
  nav::NavConfig cfg;
  EXPECT_FALSE(nav::InsNavigator(cfg, nav::InsNavigator::Mode::zupt).smooths());
  EXPECT_TRUE(nav::InsNavigator(cfg, nav::InsNavigator::Mode::zupt).smoothed_track().empty());
  cfg.smoother = "rts";
  EXPECT_TRUE(nav::InsNavigator(cfg, nav::InsNavigator::Mode::zupt).smooths());
  EXPECT_TRUE(nav::InsNavigator(cfg, nav::InsNavigator::Mode::free).smooths());
  cfg.smoother = "forward-backward";
  EXPECT_THROW(nav::InsNavigator(cfg, nav::InsNavigator::Mode::zupt), std::invalid_argument);
}

TEST(RtsSmoother, NavigateSmoothsTheTrackAndItsOutputs) {
  const test::ScratchDir d("rts-navigate");
  const std::string trial = (rts_sim::kPyShoe / "2017-11-22-11-22-03.mat").string();
  app::NavigateRequest q;
  q.source = trial;
  q.method = "zupt-ins";
  const app::NavigateResult fwd = app::navigate(q);
  q.config.smoother = "rts";
  q.trajectory_out = d / "smoothed.csv";
  const app::NavigateResult sm = app::navigate(q);
  EXPECT_EQ(fwd.smoothed_samples, 0U);
  // Every sample after the alignment window (0.5 s at 200 Hz) is smoothed; the last state is the filter's.
  ASSERT_EQ(sm.track.size(), fwd.track.size());
  EXPECT_GT(sm.smoothed_samples, sm.samples - 120);
  EXPECT_LT(sm.smoothed_samples, sm.samples);
  EXPECT_EQ(sm.final_position_m, fwd.final_position_m);
  EXPECT_EQ(sm.track.p_nb_n.back(), fwd.track.p_nb_n.back());
  EXPECT_EQ(sm.track.p_nb_n.front(), fwd.track.p_nb_n.front());
  double moved = 0.0;
  for (std::size_t i = 0; i < sm.track.size(); ++i) moved = std::max(moved, (sm.track.p_nb_n[i] - fwd.track.p_nb_n[i]).norm());
  EXPECT_GT(moved, 1e-3) << "the smoother changed nothing";
  // The forward track's saw-tooth at each stance (the position correction) is gone: a shorter path.
  EXPECT_LT(sm.distance_travelled_m, fwd.distance_travelled_m);
  // The trajectory CSV is the smoothed track, row by row.
  std::ifstream in(*q.trajectory_out);
  std::string line;
  std::getline(in, line);
  std::size_t rows = 0;
  double x_mid = 0.0;
  const std::size_t mid = sm.track.size() / 2;
  while (std::getline(in, line)) {
    if (rows == mid) {
      std::istringstream ls(line);
      std::string cell;
      std::getline(ls, cell, ',');
      std::getline(ls, cell, ',');
      x_mid = std::stod(cell);
    }
    ++rows;
  }
  EXPECT_EQ(rows, sm.track.size());
  EXPECT_NEAR(x_mid, sm.track.p_nb_n[mid].x(), 1e-5);
}

TEST(RtsSmoother, NavigateRefusesAMethodOrASourceItCannotSmooth) {
  const std::string trial = (rts_sim::kPyShoe / "2017-11-22-11-22-03.mat").string();
  app::NavigateRequest q;
  q.source = trial;
  q.method = "planar-ekf";
  q.config.smoother = "rts";
  try {
    (void)app::navigate(q);
    FAIL() << "rts accepted for planar-ekf";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "method");
    EXPECT_NE(std::string(e.what()).find("needs method ins or zupt-ins"), std::string::npos) << e.what();
  }
  // A device streams until stopped: there is no end to smooth back from.
  io::register_source_scheme("rts-device", [](const std::string& rest, const io::SourceOptions& o) {
    return std::unique_ptr<Source>(std::make_unique<rts_sim::DeviceReplay>(io::open_source("pyshoe:" + rest, o)));
  });
  q.source = "rts-device:" + trial;
  q.method = "zupt-ins";
  try {
    (void)app::navigate(q);
    FAIL() << "rts accepted on a device source";
  } catch (const app::RequestError& e) {
    EXPECT_EQ(e.field(), "source");
    EXPECT_NE(std::string(e.what()).find("streams until stopped"), std::string::npos) << e.what();
  }
  // A recording longer than the smoother's memory limit: refused naming the source, not an exhausted memory.
  q.source = trial;
  q.smoother_max_bytes = 1000 * RtsSmoother::kBytesPerNode;
  try {
    (void)app::navigate(q);
    FAIL() << "a recording over the smoother's memory limit was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1001 samples exceed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2017-11-22-11-22-03.mat"), std::string::npos) << e.what();
  }
  // Through the CLI: the option named, exit 64; a wrong value in a file: exit 2 naming the key.
  const test::ScratchDir d("rts-cli");
  std::ofstream(d / "rts.yaml") << "smoother: rts\n";
  std::ofstream(d / "bad.yaml") << "smoother: backward\n";
  auto r = test::run_memsnav("navigate '" + trial + "' --method pdr --config '" + (d / "rts.yaml").string() + "'");
  EXPECT_EQ(r.rc, 64) << r.out;
  EXPECT_NE(r.out.find("--method"), std::string::npos) << r.out;
  r = test::run_memsnav("navigate '" + trial + "' --method zupt-ins --config '" + (d / "bad.yaml").string() + "'");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("bad.yaml:1: field 'smoother'"), std::string::npos) << r.out;
}

TEST(RtsSmootherData, PyShoeMeanArmseOfflineLong) {
  // The 28 VICON trials through app::evaluate with the bundled offline configuration (detector auto,
  // smoother rts): measured mean 2-D ARMSE 0.0545 m (odd-numbered trials in file order 0.0535, even
  // 0.0555), against 0.0574 m for auto alone and the publisher's 0.0557 m with SHOE tuned per trial on
  // the truth (index.csv, read per file as published_armse_m). The smoother has no parameter to tune.
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(rts_sim::kPyShoe))
    if (e.path().extension() == ".mat") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 28U);
  std::vector<double> sums(4, 0.0), pub(3, 0.0);  // [all, odd, even] smoothed; [3] auto alone, all
  for (const bool smooth : {true, false}) {
    app::EvaluateRequest q;
    q.sources = files;
    q.navigate.method = "zupt-ins";
    q.navigate.config_files = {io::resolve_nav_config(smooth ? "foot-mounted-offline" : "foot-mounted-auto")};
    const auto r = app::evaluate(q);
    ASSERT_EQ(r.rows.size(), files.size());
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      ASSERT_TRUE(r.rows[i].armse_2d_m && r.rows[i].published_armse_m) << r.rows[i].source;
      if (!smooth) {
        sums[3] += *r.rows[i].armse_2d_m;
        continue;
      }
      sums[0] += *r.rows[i].armse_2d_m;
      sums[1 + i % 2] += *r.rows[i].armse_2d_m;
      pub[0] += *r.rows[i].published_armse_m;
      pub[1 + i % 2] += *r.rows[i].published_armse_m;
    }
  }
  const double all = sums[0] / 28.0, odd = sums[1] / 14.0, even = sums[2] / 14.0, auto_alone = sums[3] / 28.0;
  RecordProperty("mean_armse_offline_m", std::to_string(all));
  std::printf("mean 2-D ARMSE, offline (auto + rts): all %.4f m, odd %.4f, even %.4f; auto alone %.4f; publisher %.4f\n",
              all, odd, even, auto_alone, pub[0] / 28.0);
  EXPECT_LE(all, pub[0] / 28.0) << "the publisher's per-trial-tuned mean";
  EXPECT_LT(all, auto_alone);
  EXPECT_LT(odd, 0.0560);   // auto alone on that half
  EXPECT_LT(even, 0.0587);  // auto alone on that half
}
