// Welch PSD: Parseval, white-noise level, sine bin, detrend, RC filter correction with aliasing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "memsnav/core/units.hpp"
#include "memsnav/spectral/welch.hpp"

namespace sp = memsnav::spectral;
using memsnav::units::kPi;

namespace {
std::vector<double> white(std::size_t n, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, sigma);
  std::vector<double> x(n);
  for (auto& v : x) v = nd(rng);
  return x;
}
}  // namespace

TEST(Welch, ParsevalExactForRectangularTiling) {
  const auto x = white(4096, 1.7, 1);
  sp::WelchOptions o;
  o.segment_length = 512;
  o.overlap = 0.0;
  o.window = sp::Window::rectangular;
  o.detrend = sp::Detrend::none;
  const auto r = sp::welch_psd(x, 40.0, o);
  ASSERT_EQ(r.segments, 8u);
  double sum = 0.0;
  for (double p : r.psd) sum += p * r.resolution_hz();
  double ms = 0.0;
  for (double v : x) ms += v * v;
  ms /= static_cast<double>(x.size());
  EXPECT_NEAR(sum, ms, 1e-12 * ms);
}

TEST(Welch, HannIntegralEqualsVariance) {
  const auto x = white(1 << 16, 0.8, 2);
  const auto r = sp::welch_psd(x, 100.0, {});
  // Integral over 0..fs/2 equals the variance (expectation; 1 % for 2^16 samples).
  EXPECT_NEAR(sp::band_power(r, 0.0, 50.0), 0.64, 0.64 * 0.02);
}

TEST(Welch, WhiteNoiseDensityIsTwoSigmaSquaredOverFs) {
  const double sigma = 0.3, fs = 200.0;
  const auto x = white(1 << 17, sigma, 3);
  sp::WelchOptions o;
  o.segment_length = 1024;
  const auto r = sp::welch_psd(x, fs, o);
  const auto nd = sp::noise_density(r, 5.0, 90.0);
  const double expect = std::sqrt(2.0 * sigma * sigma / fs);
  EXPECT_NEAR(nd.density, expect, expect * 0.01);
  EXPECT_GT(nd.bins, 400u);
  EXPECT_DOUBLE_EQ(nd.density, nd.density_unfiltered);
  EXPECT_NEAR(r.enbw_hz, 1.5 * fs / 1024.0, 1e-9);  // Hann ENBW is 1.5 bins
}

TEST(Welch, SinePeaksAtItsBinWithItsPower) {
  const double fs = 64.0, f0 = 12.5, A = 2.0;
  std::vector<double> x(8192);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = A * std::sin(2.0 * kPi * f0 * static_cast<double>(i) / fs);
  sp::WelchOptions o;
  o.segment_length = 512;
  const auto r = sp::welch_psd(x, fs, o);
  std::size_t kmax = 0;
  for (std::size_t k = 0; k < r.psd.size(); ++k)
    if (r.psd[k] > r.psd[kmax]) kmax = k;
  EXPECT_DOUBLE_EQ(r.freq_hz[kmax], f0);
  // Power A^2/2 spread over the window's main lobe.
  EXPECT_NEAR(sp::band_power(r, f0 - 1.0, f0 + 1.0), A * A / 2.0, 0.02 * A * A / 2.0);
}

TEST(Welch, LinearDetrendRemovesARamp) {
  auto x = white(1 << 14, 0.1, 4);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += 1e-3 * static_cast<double>(i);
  sp::WelchOptions o;
  o.segment_length = 256;
  o.detrend = sp::Detrend::linear;
  const auto lin = sp::welch_psd(x, 10.0, o);
  o.detrend = sp::Detrend::mean;
  const auto mean = sp::welch_psd(x, 10.0, o);
  const double white_level = 2.0 * 0.01 / 10.0;
  EXPECT_NEAR(lin.psd[1], white_level, white_level * 0.5);
  EXPECT_GT(mean.psd[1], 10.0 * white_level);  // the ramp leaks into the low bins without it
}

TEST(Welch, RejectsBadArguments) {
  std::vector<double> x(100, 1.0);
  EXPECT_THROW(sp::welch_psd(x, 0.0, {}), std::invalid_argument);
  sp::WelchOptions o;
  o.overlap = 1.0;
  EXPECT_THROW(sp::welch_psd(x, 1.0, o), std::invalid_argument);
  EXPECT_THROW(sp::welch_psd(std::vector<double>(4, 0.0), 1.0, {}), std::invalid_argument);
  const auto r = sp::welch_psd(x, 1.0, {});
  EXPECT_THROW(sp::noise_density(r, 2.0, 3.0), std::invalid_argument);  // above Nyquist
  EXPECT_THROW(sp::noise_density(r, 0.3, 0.2), std::invalid_argument);
}

TEST(Welch, AliasedRcClosedFormMatchesTheSum) {
  const double fc = 1.06, fs = 6.06;
  for (double f : {0.1, 0.7, 1.5, 3.0}) {
    double sum = 0.0;
    for (int k = -200000; k <= 200000; ++k) sum += sp::rc_lowpass_gain2(f + k * fs, fc);
    EXPECT_NEAR(sp::rc_lowpass_aliased_gain2(f, fc, fs), sum, 1e-5 * sum) << f;
  }
}

// White noise of density S0 through a 1 Hz RC, sampled at 6 Hz: dividing out the aliased response
// recovers S0; dividing out |H|^2 alone over-corrects less than the aliasing adds.
TEST(Welch, FilterCorrectionRecoversTheSensorDensityAfterSampling) {
  const double fs_hi = 1200.0, fc = 1.0, S0 = 4e-6;  // unit^2/Hz one-sided
  const int decim = 200;                               // 6 Hz out
  const double sigma_hi = std::sqrt(S0 * fs_hi / 2.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, sigma_hi);
  // Exact one-pole discretisation (step-invariant) of the RC, fine enough that the hi-rate aliasing is nil.
  const double a = std::exp(-2.0 * kPi * fc / fs_hi);
  double y = 0.0;
  std::vector<double> out;
  const std::size_t n_out = 1 << 14;
  for (std::size_t i = 0; i < n_out * decim; ++i) {
    y = a * y + (1.0 - a) * nd(rng);
    if (i % decim == 0) out.push_back(y);
  }
  sp::WelchOptions o;
  o.segment_length = 256;
  const auto r = sp::welch_psd(out, fs_hi / decim, o);
  const auto corr = sp::noise_density(r, 0.2, 2.5, fc, true);
  EXPECT_NEAR(corr.density_unfiltered, std::sqrt(S0), 0.04 * std::sqrt(S0));
  EXPECT_TRUE(corr.filter_aliased);
  const auto plain = sp::noise_density(r, 0.2, 2.5, fc, false);
  EXPECT_GT(plain.density_unfiltered, 1.05 * std::sqrt(S0));  // aliasing not accounted for
  EXPECT_LT(corr.density, 0.8 * std::sqrt(S0));               // as measured, the filter attenuates
}

TEST(Welch, RateFromBurstyTimestampsUsesTheMeanInterval) {
  // Bursts of 5 samples 2 ms apart, one burst every 50 ms: mean interval 10 ms.
  std::vector<double> t;
  for (int b = 0; b < 200; ++b)
    for (int i = 0; i < 5; ++i) t.push_back(0.05 * b + 0.002 * i);
  EXPECT_NEAR(sp::rate_from_timestamps(t), 999.0 / (0.05 * 199 + 0.008), 1e-9);
  EXPECT_THROW(sp::rate_from_timestamps(std::vector<double>{1.0}), std::invalid_argument);
  EXPECT_THROW(sp::rate_from_timestamps(std::vector<double>{1.0, 1.0}), std::invalid_argument);
}
