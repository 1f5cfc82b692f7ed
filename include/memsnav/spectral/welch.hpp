#pragma once
// Welch power spectral density and noise density (pure; FFTW3 underneath).
//
// Welch: split x into segments of length N with overlap, remove the mean (or a line) per segment,
// multiply by a window w, take |FFT|^2 and average. One-sided density in unit^2/Hz:
//   P(f_k) = c_k * |X_k|^2 / (fs * sum w^2),  c_k = 2 except at DC and Nyquist (1),
// so the integral of P over [0, fs/2] equals the (detrended) variance of x (Parseval), and white
// noise of standard deviation sigma gives P = 2 sigma^2 / fs everywhere.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace memsnav::spectral {

enum class Window { hann, rectangular };
enum class Detrend { none, mean, linear };

struct WelchOptions {
  std::size_t segment_length = 256;  ///< N, samples per segment (clipped to the series length)
  double overlap = 0.5;              ///< fraction of N shared by successive segments, [0, 1)
  Window window = Window::hann;      ///< periodic Hann by default
  Detrend detrend = Detrend::mean;   ///< per segment
};

struct PsdResult {
  std::vector<double> freq_hz;  ///< bin frequencies k*fs/N, Hz, k = 0..N/2
  std::vector<double> psd;      ///< one-sided density, unit^2/Hz (unit = the input's unit)
  double fs_hz = 0.0;           ///< sample rate used, Hz
  std::size_t segment_length = 0;
  std::size_t segments = 0;     ///< number of averaged segments
  double enbw_hz = 0.0;         ///< equivalent noise bandwidth of one bin, Hz (fs * sum w^2 / (sum w)^2)
  double resolution_hz() const { return segment_length ? fs_hz / static_cast<double>(segment_length) : 0.0; }
};

/// Welch PSD of x sampled at fs_hz (Hz). Units: psd in (unit of x)^2/Hz. Throws std::invalid_argument
/// for fs <= 0, overlap outside [0,1), fewer than 8 samples or a segment length below 8.
PsdResult welch_psd(std::span<const double> x, double fs_hz, const WelchOptions& options = {});

/// Integral of the PSD over [f1, f2] (Hz) by the trapezoid rule on the bins: a variance, unit^2.
double band_power(const PsdResult& psd, double f1_hz, double f2_hz);

/// Single-pole RC low-pass magnitude squared |H(f)|^2 = 1 / (1 + (f/fc)^2), dimensionless.
double rc_lowpass_gain2(double f_hz, double fc_hz);

/// The same filter seen after sampling at fs: white noise through the RC folds every image f + k fs
/// into the baseband, so the sampled density is S0 * sum_k |H(f + k fs)|^2. Closed form (sum of
/// Lorentzians, a = fc/fs, x = f/fs): pi a sinh(2 pi a) / (cosh(2 pi a) - cos(2 pi x)). Dimensionless.
double rc_lowpass_aliased_gain2(double f_hz, double fc_hz, double fs_hz);

struct NoiseDensity {
  double density = 0.0;        ///< sqrt(mean PSD over the band), unit/sqrt(Hz) (as measured)
  double density_unfiltered = 0.0; ///< same after dividing each bin by |H(f)|^2 (== density when no filter)
  double f1_hz = 0.0, f2_hz = 0.0; ///< band actually used (bins inside [f1, f2]), Hz
  std::size_t bins = 0;        ///< bins averaged
  double filter_fc_hz = 0.0;   ///< RC corner divided out, Hz (0 = none)
  bool filter_aliased = false; ///< the aliased response (images folded in) was divided out
  double mean_filter_gain2 = 1.0; ///< mean |H|^2 over the band bins
  /// Relative 1-sigma uncertainty of the mean PSD (chi-square, 2 dof per segment and bin, overlap ignored).
  double rel_sigma_psd = 0.0;
};

/// Noise density over the band [f1, f2] (Hz): sqrt of the mean PSD of the bins inside it (DC bin
/// excluded). filter_fc_hz > 0 divides the bins by a single-pole RC response with that corner first
/// (the density the sensor itself would show without the filter). aliased = true divides by
/// rc_lowpass_aliased_gain2 at psd.fs_hz instead (sensor noise white far above fs, as for the test
/// bed's 6 Hz sampling behind a 1 Hz RC). Throws std::invalid_argument when no bin lies in the band.
NoiseDensity noise_density(const PsdResult& psd, double f1_hz, double f2_hz, double filter_fc_hz = 0.0,
                           bool aliased = false);

/// Sample rate (Hz) from timestamps (s): (n-1) / (t_last - t_first), i.e. the mean interval. Robust to
/// bursty timestamps (many tiny intervals then a long one) because only the end points matter.
/// Throws std::invalid_argument for fewer than two samples or a non-positive span.
double rate_from_timestamps(std::span<const double> t_s);

std::string to_string(Window w);
std::string to_string(Detrend d);

}  // namespace memsnav::spectral
