// Noise parameters recovered from simulated data whose parameters are known (seeded).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "memsnav/allan/allan.hpp"
#include "memsnav/sim/rng.hpp"

using namespace memsnav::allan;

namespace {
constexpr double kTau0 = 0.01;  // 100 Hz

// y_k = N / sqrt(tau0) w_k + b_k, b_k = b_{k-1} + K sqrt(tau0) v_k (+ optional AR(1) terms).
struct Sim {
  double n_arw, k_rrw;
  std::vector<std::pair<double, double>> gm;  // (correlation time s, std of the process)
};

std::vector<TauPoint> simulate(const Sim& s, std::size_t n, std::uint64_t seed) {
  auto eng = memsnav::sim::make_engine(seed, 3);
  std::normal_distribution<double> g(0.0, 1.0);
  StreamOptions o;
  o.tau0_s = kTau0;
  o.factors = octave_factors(Kind::oadev, n + 1);
  StreamingAllan est(o);
  std::vector<double> block;
  block.reserve(8192);
  std::vector<double> gm_state(s.gm.size(), 0.0), phi, drive;
  for (const auto& [tc, sd] : s.gm) {
    phi.push_back(std::exp(-kTau0 / tc));
    drive.push_back(sd * std::sqrt(1.0 - phi.back() * phi.back()));
  }
  const double sw = s.n_arw / std::sqrt(kTau0), sb = s.k_rrw * std::sqrt(kTau0);
  double b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    b += sb * g(eng);
    double y = 1.5 + b + sw * g(eng);
    for (std::size_t j = 0; j < gm_state.size(); ++j) {
      gm_state[j] = phi[j] * gm_state[j] + drive[j] * g(eng);
      y += gm_state[j];
    }
    block.push_back(y);
    if (block.size() == 8192) { est.push_rate(block); block.clear(); }
  }
  est.push_rate(block);
  return est.results();
}

// Exact AVAR of the simulated discrete model at factor m.
double avar_model(const Sim& s, std::size_t m) {
  const double md = static_cast<double>(m);
  const double sw = s.n_arw / std::sqrt(kTau0), sb = s.k_rrw * std::sqrt(kTau0);
  double v = sw * sw / md + sb * sb * (2.0 * md * md + 1.0) / (6.0 * md);
  for (const auto& [tc, sd] : s.gm) {
    // AVAR = Var(mean of m) - Cov(consecutive means), AR(1) autocovariance sd^2 phi^|l|
    const double phi = std::exp(-kTau0 / tc);
    double var = md, cov = 0.0;
    double pl = 1.0;
    for (std::size_t l = 1; l < m; ++l) { pl *= phi; var += 2.0 * (md - static_cast<double>(l)) * pl; }
    // sum_{l=-(m-1)}^{m-1} (m - |l|) phi^(m + l)
    double pm = std::pow(phi, md);
    double acc = md * pm;
    double up = pm, dn = pm;
    for (std::size_t l = 1; l < m; ++l) {
      up *= phi;
      dn /= phi;
      acc += (md - static_cast<double>(l)) * (up + dn);
    }
    cov = acc;
    v += sd * sd * (var - cov) / (md * md);
  }
  return v;
}
}  // namespace

TEST(AllanNoiseFit, RecoversArwAndRrw) {
  // 2e6 samples (5.6 h at 100 Hz). Statistics allow: N from ~1e6 dof -> < 0.5 %; K from the
  // longest taus (edf ~ 3..300) -> about 5 % (1 sigma); the tolerances below are ~3 sigma.
  const Sim s{0.01, 1e-4, {}};  // N = 0.01 y*sqrt(s), K = 1e-4 y/sqrt(s): crossing at tau = 173 s
  const auto pts = simulate(s, 2'000'000, 2024);
  const NoiseFit f = fit_noise(pts);
  std::cout << "recovered N/N_true = " << f.sum_n / s.n_arw << " (sum fit), " << f.n.value / s.n_arw
            << " (line); K/K_true = " << f.sum_k / s.k_rrw << " (sum fit)\n";
  EXPECT_NEAR(f.sum_n / s.n_arw, 1.0, 0.01);
  EXPECT_NEAR(f.sum_k / s.k_rrw, 1.0, 0.15);
  ASSERT_TRUE(f.n.valid);
  EXPECT_NEAR(f.n.value / s.n_arw, 1.0, 0.01);  // read at tau = 1 s on the -1/2 line
  EXPECT_LT(f.sum_b, 0.2 * s.n_arw);  // no flicker in the data: B not needed
  // every point inside a generous interval around the exact model curve
  int outside = 0;
  for (const auto& p : pts) {
    const double model = std::sqrt(avar_model(s, p.m));
    if (model < p.lo || model > p.hi) ++outside;
  }
  EXPECT_LE(outside, static_cast<int>(pts.size() / 3));  // 68 % intervals: ~1/3 may miss
}

TEST(AllanNoiseFit, BiasInstabilityFromFlickerApproximation) {
  // Flicker approximated by AR(1) processes spaced a decade apart (equal std): the ADEV has a flat
  // region; B (= min / 0.664) is compared with the same reading on the exact model curve.
  // A little rate random walk makes the curve turn up again, so the minimum is an interior one.
  const Sim s{0.003, 1e-4, {{1.0, 0.002}, {10.0, 0.002}, {100.0, 0.002}}};
  const std::size_t n = 1'000'000;
  const auto pts = simulate(s, n, 77);
  const NoiseFit f = fit_noise(pts);
  ASSERT_TRUE(f.b.valid);
  double model_min = 1e300;
  for (const auto& p : pts) model_min = std::min(model_min, std::sqrt(avar_model(s, p.m)));
  const TauPoint* at = nullptr;
  for (const auto& p : pts)
    if (p.tau_s == f.b.tau_s) at = &p;
  ASSERT_NE(at, nullptr);
  EXPECT_GT(f.b.tau_s, 1.0);
  EXPECT_LT(f.b.tau_s, 700.0);
  // tolerance from the statistics: twice the 68 % half-width at the point where B is read
  const double tol = (at->hi - at->lo) / at->dev;
  std::cout << "B reading / model minimum = " << f.b.value * 0.664 / model_min << " (tolerance " << tol
            << ", read at tau " << f.b.tau_s << " s)\n";
  EXPECT_NEAR(f.b.value * 0.664 / model_min, 1.0, tol) << "B read at tau " << f.b.tau_s << " s";
  for (const auto& p : pts) {
    const double model = std::sqrt(avar_model(s, p.m));
    // 3-sigma-ish: widen the 68 % interval threefold
    EXPECT_GT(model, p.dev - 3.0 * (p.dev - p.lo)) << "tau " << p.tau_s;
    EXPECT_LT(model, p.dev + 3.0 * (p.hi - p.dev)) << "tau " << p.tau_s;
  }
}
