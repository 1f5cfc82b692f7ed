#include "memsnav/spectral/welch.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::spectral {
namespace {

// RAII for the FFTW buffers and plan: one plan per segment length, reused over all segments.
class R2cPlan {
 public:
  explicit R2cPlan(std::size_t n) : n_(n) {
    in_ = static_cast<double*>(fftw_malloc(sizeof(double) * n));
    out_ = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1)));
    if (!in_ || !out_) throw std::bad_alloc();
    plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, out_, FFTW_ESTIMATE);
    if (!plan_) throw std::runtime_error("FFTW could not plan a transform");
  }
  ~R2cPlan() {
    if (plan_) fftw_destroy_plan(plan_);
    fftw_free(in_);
    fftw_free(out_);
  }
  R2cPlan(const R2cPlan&) = delete;
  R2cPlan& operator=(const R2cPlan&) = delete;
  double* in() { return in_; }
  void run() { fftw_execute(plan_); }
  double power(std::size_t k) const { return out_[k][0] * out_[k][0] + out_[k][1] * out_[k][1]; }

 private:
  std::size_t n_;
  double* in_ = nullptr;
  fftw_complex* out_ = nullptr;
  fftw_plan plan_ = nullptr;
};

std::vector<double> make_window(Window w, std::size_t n) {
  std::vector<double> v(n, 1.0);
  if (w == Window::hann) {
    // Periodic Hann: the form whose overlapped copies at 50 % sum to a constant.
    for (std::size_t i = 0; i < n; ++i)
      v[i] = 0.5 * (1.0 - std::cos(2.0 * units::kPi * static_cast<double>(i) / static_cast<double>(n)));
  }
  return v;
}

void detrend_segment(double* x, std::size_t n, Detrend d) {
  if (d == Detrend::none) return;
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += x[i];
  mean /= static_cast<double>(n);
  if (d == Detrend::mean) {
    for (std::size_t i = 0; i < n; ++i) x[i] -= mean;
    return;
  }
  // Least-squares line against the centred index i - (n-1)/2 (orthogonal to the constant).
  const double c = 0.5 * static_cast<double>(n - 1);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) - c;
    sxy += u * (x[i] - mean);
    sxx += u * u;
  }
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  for (std::size_t i = 0; i < n; ++i) x[i] -= mean + slope * (static_cast<double>(i) - c);
}

}  // namespace

PsdResult welch_psd(std::span<const double> x, double fs_hz, const WelchOptions& options) {
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz)) throw std::invalid_argument("welch_psd: sample rate must be > 0");
  if (!(options.overlap >= 0.0 && options.overlap < 1.0))
    throw std::invalid_argument("welch_psd: overlap must be in [0, 1)");
  if (x.size() < 8) throw std::invalid_argument("welch_psd: need at least 8 samples");
  const std::size_t n = std::min(options.segment_length, x.size());
  if (n < 8) throw std::invalid_argument("welch_psd: segment length must be at least 8");
  const auto overlap_samples = static_cast<std::size_t>(std::lround(options.overlap * static_cast<double>(n)));
  const std::size_t step = std::max<std::size_t>(1, n - std::min(overlap_samples, n - 1));
  const std::size_t segments = 1 + (x.size() - n) / step;

  const std::vector<double> w = make_window(options.window, n);
  double sum_w = 0.0, sum_w2 = 0.0;
  for (double v : w) {
    sum_w += v;
    sum_w2 += v * v;
  }

  const std::size_t bins = n / 2 + 1;
  PsdResult r;
  r.fs_hz = fs_hz;
  r.segment_length = n;
  r.segments = segments;
  r.enbw_hz = fs_hz * sum_w2 / (sum_w * sum_w);
  r.freq_hz.resize(bins);
  r.psd.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k) r.freq_hz[k] = static_cast<double>(k) * fs_hz / static_cast<double>(n);

  R2cPlan plan(n);
  double* buf = plan.in();
  for (std::size_t s = 0; s < segments; ++s) {
    const std::size_t off = s * step;
    std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(off), n, buf);
    detrend_segment(buf, n, options.detrend);
    for (std::size_t i = 0; i < n; ++i) buf[i] *= w[i];
    plan.run();
    for (std::size_t k = 0; k < bins; ++k) r.psd[k] += plan.power(k);
  }
  // Density normalisation: |X|^2 / (fs * sum w^2), averaged, doubled for the folded negative frequencies
  // (not at DC, nor at Nyquist when N is even).
  const double scale = 1.0 / (fs_hz * sum_w2 * static_cast<double>(segments));
  for (std::size_t k = 0; k < bins; ++k) {
    const bool unpaired = (k == 0) || (n % 2 == 0 && k == n / 2);
    r.psd[k] *= scale * (unpaired ? 1.0 : 2.0);
  }
  return r;
}

double band_power(const PsdResult& psd, double f1_hz, double f2_hz) {
  if (psd.freq_hz.size() < 2) return 0.0;
  const double df = psd.freq_hz[1] - psd.freq_hz[0];
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < psd.freq_hz.size(); ++k) {
    const double a = psd.freq_hz[k], b = psd.freq_hz[k + 1];
    const double lo = std::max(a, f1_hz), hi = std::min(b, f2_hz);
    if (hi <= lo) continue;
    // Linear interpolation of the PSD over the part of [a, b] inside the band.
    const double pa = psd.psd[k] + (psd.psd[k + 1] - psd.psd[k]) * (lo - a) / df;
    const double pb = psd.psd[k] + (psd.psd[k + 1] - psd.psd[k]) * (hi - a) / df;
    sum += 0.5 * (pa + pb) * (hi - lo);
  }
  return sum;
}

double rc_lowpass_gain2(double f_hz, double fc_hz) {
  if (!(fc_hz > 0.0)) return 1.0;
  const double u = f_hz / fc_hz;
  return 1.0 / (1.0 + u * u);
}

double rc_lowpass_aliased_gain2(double f_hz, double fc_hz, double fs_hz) {
  if (!(fc_hz > 0.0)) return 1.0;
  if (!(fs_hz > 0.0)) throw std::invalid_argument("rc_lowpass_aliased_gain2: sample rate must be > 0");
  const double a = fc_hz / fs_hz;
  const double x = f_hz / fs_hz;
  const double two_pi_a = 2.0 * units::kPi * a;
  // fc far above fs: every image passes, the sum tends to pi a (sinh/cosh -> 1).
  if (two_pi_a > 300.0) return units::kPi * a;
  return units::kPi * a * std::sinh(two_pi_a) / (std::cosh(two_pi_a) - std::cos(2.0 * units::kPi * x));
}

NoiseDensity noise_density(const PsdResult& psd, double f1_hz, double f2_hz, double filter_fc_hz, bool aliased) {
  if (!(f2_hz > f1_hz)) throw std::invalid_argument("noise_density: band needs f2 > f1");
  NoiseDensity nd;
  nd.filter_fc_hz = filter_fc_hz > 0.0 ? filter_fc_hz : 0.0;
  nd.filter_aliased = aliased && nd.filter_fc_hz > 0.0;
  double sum = 0.0, sum_corr = 0.0, sum_g2 = 0.0;
  double lo = 0.0, hi = 0.0;
  for (std::size_t k = 1; k < psd.freq_hz.size(); ++k) {
    const double f = psd.freq_hz[k];
    if (f < f1_hz || f > f2_hz) continue;
    const double g2 = nd.filter_aliased ? rc_lowpass_aliased_gain2(f, nd.filter_fc_hz, psd.fs_hz)
                                        : rc_lowpass_gain2(f, nd.filter_fc_hz);
    sum += psd.psd[k];
    sum_corr += psd.psd[k] / g2;
    sum_g2 += g2;
    if (nd.bins == 0) lo = f;
    hi = f;
    ++nd.bins;
  }
  if (nd.bins == 0) throw std::invalid_argument("noise_density: no frequency bin inside the band");
  const double m = static_cast<double>(nd.bins);
  nd.density = std::sqrt(sum / m);
  nd.density_unfiltered = std::sqrt(sum_corr / m);
  nd.mean_filter_gain2 = sum_g2 / m;
  nd.f1_hz = lo;
  nd.f2_hz = hi;
  nd.rel_sigma_psd = 1.0 / std::sqrt(static_cast<double>(psd.segments) * m);
  return nd;
}

double rate_from_timestamps(std::span<const double> t_s) {
  if (t_s.size() < 2) throw std::invalid_argument("rate_from_timestamps: need at least two samples");
  const double span = t_s.back() - t_s.front();
  if (!(span > 0.0)) throw std::invalid_argument("rate_from_timestamps: timestamps do not advance");
  return static_cast<double>(t_s.size() - 1) / span;
}

std::string to_string(Window w) { return w == Window::hann ? "hann" : "rectangular"; }
std::string to_string(Detrend d) {
  switch (d) {
    case Detrend::none: return "none";
    case Detrend::mean: return "mean";
    case Detrend::linear: return "linear";
  }
  return "?";
}

}  // namespace memsnav::spectral
