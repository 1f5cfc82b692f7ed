// The fixed-interval RTS smoother of the 15-state filter (nav/rts_smoother.hpp): on seeded simulated
// stop-and-go runs with zero-velocity updates the smoothed track is closer to the truth than the
// filtered one; without updates it equals the filtered track; it ends on the filter's last state; and
// the navigator and the navigate job offer it only where it applies.
//
// The simulation is the one of the NEES tests (stop_and_go_sim.hpp).
#include <gtest/gtest.h>

#include <algorithm>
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
#include "device_replay.hpp"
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
#include "stop_and_go_sim.hpp"

using namespace memsnav;
using namespace memsnav::nav::ins;

namespace rts_sim {

struct Result {
  std::vector<Eigen::Vector3d> p_true, p_filtered, v_true, v_filtered;
  std::vector<NominalState> smoothed;
  InsState last;
};

// One seeded run (stop_and_go_sim.hpp) at 100 Hz; ZUPT at every still sample when zupt is set; the
// smoother fed as InsNavigator does.
Result run(std::uint64_t seed, double seconds, bool zupt) {
  const double rate = 100.0;
  memsnav::test::StopAndGoSim sim(seed, rate, InitialSigmas{});
  Eskf f(sim.noise(), units::kStandardGravity);
  f.initialize(sim.initial_estimate());
  RtsSmoother rts;
  Result out;
  const auto n = static_cast<int>(seconds * rate);
  for (int k = 0; k <= n; ++k) {
    const nav::ImuSample& meas = sim.step();
    rts.corrected(f.state());
    if (f.propagate(meas)) rts.predicted(f.last_transition(), f.state());
    if (zupt && sim.still() && k > 0) f.update(sim.zupt(f.state(), 0.01));
    if (k > 0) {
      out.p_true.push_back(sim.truth().p_nb_n);
      out.p_filtered.push_back(f.state().p_nb_n);
      out.v_true.push_back(sim.truth().v_nb_n);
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

}  // namespace rts_sim

TEST(RtsSmoother, SmoothedTrackIsCloserToTheTruthThanTheFilteredOne) {
  // Velocity is what the stances observe: the smoother carries each stance's update back through the
  // swing before it. Position keeps the unobservable drift both share (the integral of the velocity
  // errors between stances), so it improves less.
  double p_filtered = 0.0, p_smoothed = 0.0, v_ratio = 0.0;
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
    EXPECT_LT(vsm, 0.85 * vf) << "run " << r << ": rms velocity error filtered " << vf << " m/s, smoothed " << vsm;
    v_ratio += vsm / vf;
    p_filtered += rts_sim::rms(res.p_true, res.p_filtered);
    p_smoothed += rts_sim::rms(res.p_true, ps);
  }
  // Measured: velocity ratios 0.41-0.77 (mean 0.53), position 0.80-1.04 of the filtered error.
  EXPECT_LT(v_ratio / runs, 0.65);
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
    return std::unique_ptr<Source>(std::make_unique<test::DeviceReplay>(io::open_source("pyshoe:" + rest, o)));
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
