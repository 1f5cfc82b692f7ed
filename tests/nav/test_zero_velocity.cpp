// Zero-velocity detectors: statistics on known inputs, subsets of axes, causality, the adaptive
// threshold across gait intensities, configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "memsnav/nav/zero_velocity.hpp"
#include "memsnav/core/units.hpp"

using namespace memsnav;

namespace {

using memsnav::units::kStandardGravity;
constexpr double kRate = 200.0;
constexpr nav::AxisMask kAll = nav::kAccX | nav::kAccY | nav::kAccZ | nav::kGyroX | nav::kGyroY | nav::kGyroZ;

// A foot-like signal: still phases of `still_s` alternating with swings of amplitude `amp`
// (acc m/s^2, gyro rad/s scaled), plus white noise of the given sigmas.
std::vector<nav::ImuSample> gait(double still_s, double swing_s, double amp, int cycles, unsigned seed,
                                 std::vector<bool>* truth, double sa = 0.02, double sw = 0.002) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::vector<nav::ImuSample> v;
  const double dt = 1.0 / kRate;
  std::int64_t k = 0;
  for (int c = 0; c < cycles; ++c) {
    const int ns = static_cast<int>(still_s * kRate), nw = static_cast<int>(swing_s * kRate);
    for (int i = 0; i < ns + nw; ++i, ++k) {
      nav::ImuSample s;
      s.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(k) * dt * 1e9));
      s.present = kAll;
      const bool swing = i >= ns;
      const double ph = swing ? std::sin(std::numbers::pi * (i - ns) / nw) : 0.0;
      s.f_ib_b = Eigen::Vector3d(amp * ph, 0.3 * amp * ph, -kStandardGravity + 0.5 * amp * ph * ph);
      s.w_ib_b = Eigen::Vector3d(0.2 * amp * ph, 0.5 * amp * ph, 0.05 * amp * ph);
      for (int a = 0; a < 3; ++a) {
        s.f_ib_b[a] += sa * n01(rng);
        s.w_ib_b[a] += sw * n01(rng);
      }
      v.push_back(s);
      if (truth) truth->push_back(!swing);
    }
  }
  return v;
}

nav::DetectorConfig cfg(const char* kind, double thr) {
  nav::DetectorConfig c;
  c.kind = kind;
  c.threshold = thr;
  c.sigma_a_mps2 = 0.02;
  c.sigma_w_radps = 0.002;
  return c;
}

double agreement(const std::vector<nav::ZvDecision>& d, const std::vector<bool>& truth) {
  std::size_t ok = 0;
  for (std::size_t i = 0; i < d.size(); ++i) ok += (d[i].still == truth[i]) ? 1U : 0U;
  return static_cast<double>(ok) / static_cast<double>(d.size());
}

}  // namespace

TEST(ZeroVelocity, ShoeStatisticOfPureNoiseIsAboutItsDegreesOfFreedom) {
  // At rest with the sigmas equal to the true noise, each acc/gyro term is chi-square: E[T] close to 6
  // (the acc term loses ~1 dof per W to the gravity direction fit).
  std::vector<bool> truth;
  const auto v = gait(10.0, 0.0, 0.0, 1, 1, &truth);
  const auto d = nav::detect_zero_velocity(v, cfg("shoe", 100.0), nav::ImuNoise{}, kStandardGravity, kRate, kAll);
  double mean = 0.0;
  std::size_t n = 0;
  for (const auto& x : d)
    if (x.valid) {
      mean += x.statistic;
      ++n;
    }
  mean /= static_cast<double>(n);
  EXPECT_GT(mean, 4.5);
  EXPECT_LT(mean, 6.5);
  EXPECT_FALSE(d[0].valid);
  EXPECT_TRUE(d[10].valid && d[10].still);
}

TEST(ZeroVelocity, EveryKindSeparatesStanceFromSwing) {
  std::vector<bool> truth;
  const auto v = gait(0.4, 0.6, 20.0, 10, 2, &truth);
  for (const char* k : {"shoe", "ared", "amv", "mag", "adaptive"}) {
    const double thr = std::string(k) == "adaptive" ? 0.0 : 200.0;
    const auto d = nav::detect_zero_velocity(v, cfg(k, thr), nav::ImuNoise{}, kStandardGravity, kRate, kAll);
    // amv sees only the change of acceleration: the slow ends of each swing look still.
    EXPECT_GT(agreement(d, truth), std::string(k) == "amv" ? 0.85 : 0.9) << k;
  }
}

TEST(ZeroVelocity, PlanarSubsetOfAxes) {
  // acc x, y and gyro z only: the shoe acc term falls back to the moving variance; gravity (z) unseen.
  std::vector<bool> truth;
  auto v = gait(0.5, 0.5, 20.0, 8, 3, &truth);
  for (auto& s : v) {
    s.present = nav::kPlanarAxes;
    s.f_ib_b.z() = 0.0;
    s.w_ib_b.x() = s.w_ib_b.y() = 0.0;
  }
  const auto d = nav::detect_zero_velocity(v, cfg("shoe", 50.0), nav::ImuNoise{}, kStandardGravity, kRate, nav::kPlanarAxes);
  EXPECT_GT(agreement(d, truth), 0.9);
  const auto m = nav::detect_zero_velocity(v, cfg("mag", 50.0), nav::ImuNoise{}, kStandardGravity, kRate, nav::kPlanarAxes);
  EXPECT_GT(agreement(m, truth), 0.8);
}

TEST(ZeroVelocity, CausalDecisionIgnoresTheFuture) {
  std::vector<bool> truth;
  auto v = gait(0.4, 0.6, 20.0, 6, 4, &truth);
  const auto a = nav::detect_zero_velocity(v, cfg("adaptive", 0.0), nav::ImuNoise{}, kStandardGravity, kRate, kAll);
  const std::size_t cut = v.size() / 2;
  for (std::size_t i = cut; i < v.size(); ++i) v[i].f_ib_b *= 3.0;  // change the future only
  const auto b = nav::detect_zero_velocity(v, cfg("adaptive", 0.0), nav::ImuNoise{}, kStandardGravity, kRate, kAll);
  for (std::size_t i = 0; i < cut; ++i) {
    ASSERT_EQ(a[i].still, b[i].still) << i;
    ASSERT_EQ(a[i].statistic, b[i].statistic) << i;
  }
}

TEST(ZeroVelocity, AdaptiveServesSlowWalkAndRunWithOneSetting) {
  // Slow walk (long quiet stances) and a run (short stances with 10x the vibration): one fixed SHOE
  // threshold cannot serve both; the adaptive detector does with its default.
  std::vector<bool> tw, tr;
  const auto walk = gait(0.5, 0.7, 8.0, 12, 5, &tw, 0.02, 0.002);
  const auto run = gait(0.15, 0.45, 40.0, 20, 6, &tr, 0.2, 0.02);
  nav::DetectorConfig a = cfg("adaptive", 0.0);
  const double aw = agreement(nav::detect_zero_velocity(walk, a, nav::ImuNoise{}, kStandardGravity, kRate, kAll), tw);
  const double ar = agreement(nav::detect_zero_velocity(run, a, nav::ImuNoise{}, kStandardGravity, kRate, kAll), tr);
  EXPECT_GT(aw, 0.9);
  EXPECT_GT(ar, 0.85);
  // The fixed threshold tuned for the walk loses most of the run's stances.
  const double thr_walk = 30.0;
  const double fr = agreement(nav::detect_zero_velocity(run, cfg("shoe", thr_walk), nav::ImuNoise{}, kStandardGravity, kRate, kAll), tr);
  EXPECT_LT(fr, ar);
}

TEST(ZeroVelocity, MinimumStanceAndHysteresis) {
  std::vector<bool> truth;
  const auto v = gait(0.3, 0.5, 20.0, 6, 7, &truth);
  nav::DetectorConfig c = cfg("shoe", 200.0);
  c.min_still_s = 0.5;  // longer than every stance: nothing is still
  const auto d = nav::detect_zero_velocity(v, c, nav::ImuNoise{}, kStandardGravity, kRate, kAll);
  std::size_t still = 0;
  for (const auto& x : d) still += x.still ? 1U : 0U;
  EXPECT_EQ(still, 0U);
  c.min_still_s = 0.1;
  c.hysteresis = 3.0;
  const auto h = nav::detect_zero_velocity(v, c, nav::ImuNoise{}, kStandardGravity, kRate, kAll);
  // 0.1 s of each 0.3 s stance is spent waiting: at most 1 - 0.1/0.8 = 0.875 agreement.
  EXPECT_GT(agreement(h, truth), 0.8);
  EXPECT_FALSE(h[static_cast<std::size_t>(0.05 * kRate)].still);
  EXPECT_TRUE(h[static_cast<std::size_t>(0.2 * kRate)].still);
}

TEST(ZeroVelocity, BadConfigurationThrows) {
  const nav::ImuNoise n;
  EXPECT_THROW(nav::ZeroVelocityDetector(cfg("nosuch", 1.0), n, kStandardGravity, kRate, kAll), std::invalid_argument);
  nav::DetectorConfig w = cfg("shoe", 1.0);
  w.window = 1;
  EXPECT_THROW(nav::ZeroVelocityDetector(w, n, kStandardGravity, kRate, kAll), std::invalid_argument);
  EXPECT_THROW(nav::ZeroVelocityDetector(cfg("shoe", 1.0), n, kStandardGravity, 0.0, kAll), std::invalid_argument);
  EXPECT_THROW(nav::ZeroVelocityDetector(cfg("ared", 1.0), n, kStandardGravity, kRate, nav::kAccX | nav::kAccY), std::invalid_argument);
  EXPECT_THROW(nav::ZeroVelocityDetector(cfg("adaptive", 1.5), n, kStandardGravity, kRate, kAll), std::invalid_argument);
  EXPECT_EQ(nav::parse_detector_kind("amv"), nav::DetectorKind::amv);
  EXPECT_EQ(nav::detector_kind_name(nav::DetectorKind::mag), "mag");
}
