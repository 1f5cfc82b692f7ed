// Redundant sensors (median and majority vote with injected spikes) and the Butterworth low-pass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "memsnav/nav/redundant.hpp"

using namespace memsnav::nav;
using namespace memsnav::nav::redundant;

TEST(Redundant, MedianOddAndEven) {
  const std::vector<double> odd{3.0, -1.0, 7.0};
  const std::vector<double> even{4.0, 1.0, 2.0, 100.0};
  EXPECT_DOUBLE_EQ(median(odd), 3.0);
  EXPECT_DOUBLE_EQ(median(even), 3.0);
  EXPECT_THROW(median(std::vector<double>{}), std::invalid_argument);
  const Fused f = median_fused(even, 5.0);
  EXPECT_EQ(f.rejected, 1U << 3);  // 100 is far from the median
}

TEST(Redundant, VoteOutvotesASpike) {
  const std::vector<double> v{9.80, 9.82, 45.0};  // third unit spiked
  const Fused f = vote(v, 0.1);
  EXPECT_TRUE(f.majority);
  EXPECT_EQ(f.used, 2U);
  EXPECT_EQ(f.rejected, 1U << 2);
  EXPECT_NEAR(f.value, 9.81, 1e-12);
  // Five units, two spikes in opposite directions.
  const Fused g = vote(std::vector<double>{-30.0, 1.0, 1.02, 0.98, 50.0}, 0.1);
  EXPECT_TRUE(g.majority);
  EXPECT_EQ(g.rejected, (1U << 0) | (1U << 4));
  EXPECT_NEAR(g.value, 1.0, 1e-12);
  // No majority: median, nothing flagged.
  const Fused h = vote(std::vector<double>{0.0, 5.0, 10.0}, 0.1);
  EXPECT_FALSE(h.majority);
  EXPECT_EQ(h.rejected, 0U);
  EXPECT_DOUBLE_EQ(h.value, 5.0);
  EXPECT_THROW(vote(std::vector<double>{}, 0.1), std::invalid_argument);
  EXPECT_THROW(vote(std::vector<double>(33, 0.0), 0.1), std::invalid_argument);
}

TEST(Redundant, ParseFusion) {
  EXPECT_EQ(parse_fusion("median"), Fusion::median);
  EXPECT_EQ(parse_fusion("vote"), Fusion::vote);
  EXPECT_EQ(to_string(Fusion::vote), "vote");
  EXPECT_THROW(parse_fusion("mean"), std::invalid_argument);
}

namespace {

// N units on the same axes: truth plus white noise, and large spikes on each unit at random (the
// report's "noise spikes"), on fewer than half of the units of an axis at any one time (the most that
// fusion can outvote).
struct SpikyRun {
  std::vector<std::vector<ImuSample>> units;
  std::vector<Eigen::Vector3d> f_true, w_true;
  std::size_t spikes = 0;
};
SpikyRun spiky_run(std::size_t n, std::size_t n_units, double spike_prob) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SpikyRun run;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 0.01;
    const Eigen::Vector3d f(std::sin(t), 0.5 * std::cos(2.0 * t), -9.80665);
    const Eigen::Vector3d w(0.1 * std::sin(3.0 * t), 0.0, 0.5 * std::cos(t));
    run.f_true.push_back(f);
    run.w_true.push_back(w);
    std::vector<ImuSample> s(n_units);
    std::array<std::size_t, 6> spiked{};
    const std::size_t cap = (n_units - 1) / 2;
    for (auto& x : s) {
      x.t_ns = static_cast<std::int64_t>(i) * 10'000'000;
      x.present = kAccX | kAccY | kAccZ | kGyroX | kGyroY | kGyroZ;
      for (Eigen::Index k = 0; k < 3; ++k) {
        x.f_ib_b(k) = f(k) + 0.02 * noise(rng);
        x.w_ib_b(k) = w(k) + 0.002 * noise(rng);
        const auto a = static_cast<std::size_t>(k);
        if (u(rng) < spike_prob && spiked[a] < cap) {
          x.f_ib_b(k) += (u(rng) < 0.5 ? -1.0 : 1.0) * (5.0 + 20.0 * u(rng));
          ++spiked[a];
          ++run.spikes;
        }
        if (u(rng) < spike_prob && spiked[a + 3] < cap) {
          x.w_ib_b(k) += (u(rng) < 0.5 ? -1.0 : 1.0) * (1.0 + 3.0 * u(rng));
          ++spiked[a + 3];
          ++run.spikes;
        }
      }
    }
    run.units.push_back(s);
  }
  return run;
}

}  // namespace

TEST(Redundant, FusedStreamRejectsInjectedSpikes) {
  for (std::size_t n_units : {3U, 5U})
  for (Fusion method : {Fusion::vote, Fusion::median}) {
    const SpikyRun run = spiky_run(20000, n_units, 0.02);
    ASSERT_GT(run.spikes, 1000U);
    RedundantConfig cfg;
    cfg.method = method;
    cfg.acc_tolerance_mps2 = 0.2;   // 10 sigma of the noise
    cfg.gyro_tolerance_radps = 0.02;
    FusionStats stats;
    double max_f = 0.0, max_w = 0.0, max_single = 0.0;
    for (std::size_t i = 0; i < run.units.size(); ++i) {
      const ImuSample fused = fuse(run.units[i], cfg, &stats);
      max_f = std::max(max_f, (fused.f_ib_b - run.f_true[i]).cwiseAbs().maxCoeff());
      max_w = std::max(max_w, (fused.w_ib_b - run.w_true[i]).cwiseAbs().maxCoeff());
      max_single = std::max(max_single, (run.units[i][0].f_ib_b - run.f_true[i]).cwiseAbs().maxCoeff());
    }
    EXPECT_GT(max_single, 5.0);  // one unit alone carries the spikes
    EXPECT_LT(max_f, 0.15) << to_string(method) << " " << n_units;  // fused: noise only (spikes on two units at once are rare)
    EXPECT_LT(max_w, 0.015) << to_string(method) << " " << n_units;
    EXPECT_EQ(stats.samples, run.units.size());
    std::size_t rejected = 0;
    for (auto r : stats.rejected) rejected += r;
    // Every spike is flagged (plus a few noise readings beyond tolerance with the median).
    EXPECT_GE(rejected, run.spikes * 99 / 100) << to_string(method) << " " << n_units;
    EXPECT_LE(rejected, run.spikes * 101 / 100 + 10) << to_string(method) << " " << n_units;
  }
}

TEST(Redundant, ClippedUnitsDoNotVoteAndTimesMustMatch) {
  std::array<ImuSample, 3> s{};
  for (auto& x : s) {
    x.present = kAccX | kAccY | kAccZ | kGyroX | kGyroY | kGyroZ;
    x.f_ib_b = Eigen::Vector3d(0.0, 0.0, -9.81);
  }
  s[0].f_ib_b.z() = -19.6;  // a +-2 g part clipped at the heel strike
  s[0].acc_clipped[2] = true;
  s[1].f_ib_b.z() = -60.0;  // wide-range parts see the shock
  s[2].f_ib_b.z() = -60.2;
  const ImuSample f = fuse(s, RedundantConfig{});
  EXPECT_NEAR(f.f_ib_b.z(), -60.1, 1e-12);
  EXPECT_FALSE(f.acc_clipped[2]);
  for (auto& x : s) x.acc_clipped[2] = true;
  EXPECT_TRUE(fuse(s, RedundantConfig{}).acc_clipped[2]);
  s[1].t_ns = 5;
  EXPECT_THROW(fuse(s, RedundantConfig{}), std::invalid_argument);
  EXPECT_THROW(fuse(std::span<const ImuSample>{}, RedundantConfig{}), std::invalid_argument);
}

TEST(LowPass, ButterworthGainAtDcCutoffAndStopband) {
  const double rate = 1000.0, fc = 20.0;
  const BiquadCoefficients c = butterworth_lowpass(fc, rate);
  EXPECT_NEAR(gain(c, 0.0, rate), 1.0, 1e-12);
  EXPECT_NEAR(gain(c, fc, rate), 1.0 / std::sqrt(2.0), 1e-9);
  // Second order: -40 dB/decade well above the cutoff (a bit more near Nyquist, bilinear zero there).
  EXPECT_LT(gain(c, 200.0, rate), 0.0105);
  EXPECT_GT(gain(c, 200.0, rate), 0.005);
  EXPECT_THROW(butterworth_lowpass(500.0, rate), std::invalid_argument);
  EXPECT_THROW(butterworth_lowpass(0.0, rate), std::invalid_argument);
}

TEST(LowPass, FilteredSinusoidsHaveTheDesignedGainAndConstantsPassUnchanged) {
  const double rate = 1000.0, fc = 20.0;
  const BiquadCoefficients c = butterworth_lowpass(fc, rate);
  for (double f : {2.0, 20.0, 100.0}) {
    Biquad b(c);
    double peak = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const double y = b.step(std::sin(2.0 * std::numbers::pi * f * i / rate));
      if (i > 10000) peak = std::max(peak, std::abs(y));
    }
    EXPECT_NEAR(peak, gain(c, f, rate), 2e-3 * gain(c, 2.0, rate)) << f << " Hz";
  }
  Biquad g(c);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(g.step(-9.80665), -9.80665, 1e-12);  // no start transient
}

TEST(LowPass, ImuLowPassRemovesVibrationAndKeepsGravity) {
  // 1 kHz data: 1 Hz motion plus a 150 Hz vibration; a 20 Hz low-pass before decimation to 100 Hz.
  ImuLowPass lp(20.0, 1000.0);
  double max_err = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const double t = i * 1e-3;
    ImuSample s;
    s.t_ns = static_cast<std::int64_t>(i) * 1'000'000;
    s.f_ib_b = Eigen::Vector3d(0.3 * std::sin(2.0 * std::numbers::pi * t) + 2.0 * std::sin(2.0 * std::numbers::pi * 150.0 * t),
                               0.0, -9.80665);
    s.w_ib_b = Eigen::Vector3d(0.0, 0.0, 0.2);
    s.dtheta_b = Eigen::Vector3d::Zero();
    const ImuSample y = lp.step(s);
    EXPECT_EQ(y.t_ns, s.t_ns);
    EXPECT_FALSE(y.dtheta_b.has_value());
    EXPECT_NEAR(y.f_ib_b.z(), -9.80665, 1e-9);
    EXPECT_NEAR(y.w_ib_b.z(), 0.2, 1e-12);
    // Expected: the 1 Hz motion delayed by the filter's group delay (~11 ms at 20 Hz, 2nd order).
    if (i > 1000) max_err = std::max(max_err, std::abs(y.f_ib_b.x() - 0.3 * std::sin(2.0 * std::numbers::pi * (t - 0.0113))));
  }
  EXPECT_LT(max_err, 0.05);  // the 2 m/s^2 vibration is down to ~0.04
}
