#pragma once
// Allan-family deviations (NIST SP 1065 definitions), computed either exactly in memory or by a
// streaming estimator whose memory does not depend on the record length.
//
// Internally everything works on phase x (the integral of the rate): for rate data y_i (gyro rad/s or
// deg/s, accelerometer m/s^2 or g) x_{i+1} = x_i + y_i * tau0. A deviation at tau = m * tau0 is in the
// units of y (the channel's units); TDEV is in the units of x (y * s).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav::allan {

/// How chi-square quantiles are computed. The 5-argument chi2_bounds uses stable32.
enum class Chi2Method {
  /// Stable32's approximation: edf > 100 Abramowitz & Stegun 26.4.17 with the 26.2.22 normal quantile
  /// (and Stable32's a1 = 0.27601 misprint); edf <= 100 a search stopped at 1e-4 relative error in
  /// the upper-tail probability. Up to ~1e-3 relative from the exact quantile (see docs/allan.md).
  /// Where that stop rule leaves p more than 1 % off (p < ~0.01) or stalls (p > ~0.999) the exact
  /// quantile is returned instead.
  stable32,
  exact,  ///< exact quantile (boost::math)
};
/// Quantile of chi-square(edf) at lower-tail probability p (0 < p < 1); edf > 0 (not necessarily whole).
double chi2_quantile(double edf, double p, Chi2Method method);
void chi2_bounds(double sigma, double edf, double confidence, double& lo, double& hi, Chi2Method method);
/// erf(1/sqrt 2), the two-sided 1-sigma confidence. Stable32's tables labelled "Confidence Factor =
/// 0.683" are computed with this value (measured: 0.683 itself misses them by up to 3e-4 relative).
inline constexpr double kOneSigmaConfidence = 0.68268949213708585;

enum class Kind { adev, oadev, mdev, hdev, ohdev, tdev };

/// "adev", "oadev", ... -> Kind; nullopt for an unknown name.
std::optional<Kind> parse_kind(std::string_view name);
std::string_view kind_name(Kind k);
/// Order of the phase difference the kind uses: 2 (Allan family) or 3 (Hadamard).
int kind_diff_order(Kind k);
bool kind_overlapping(Kind k);
bool kind_modified(Kind k);  ///< mdev, tdev

/// Smallest number of phase points for which averaging factor m has at least one term.
std::size_t min_phase_points(Kind k, std::size_t m);
/// Number of terms (squared differences) the estimator sums for `n_phase` phase points at factor m
/// (0 when the record is too short).
std::size_t n_terms(Kind k, std::size_t n_phase, std::size_t m);

/// Averaging factors m (tau = m * tau0) up to the largest one with at least one term.
/// octave: 1, 2, 4, ...; per_decade K: round(10^(j/K)), de-duplicated; all: 1, 2, 3, ...
std::vector<std::size_t> octave_factors(Kind k, std::size_t n_phase);
std::vector<std::size_t> decade_factors(Kind k, std::size_t n_phase, int per_decade);
std::vector<std::size_t> all_factors(Kind k, std::size_t n_phase);

/// One averaging time's result. dev in the channel's units (TDEV: units * s); lo/hi are the
/// confidence bounds (0 when not computed), edf the equivalent degrees of freedom, alpha the noise
/// exponent of S_y(f) ~ f^alpha used for them (2 white PM, 1 flicker PM, 0 white FM, -1 flicker FM,
/// -2 random-walk FM).
struct TauPoint {
  std::size_t m = 0;
  double tau_s = 0.0;
  double dev = 0.0;
  std::size_t n_terms = 0;
  double lo = 0.0;
  double hi = 0.0;
  double edf = 0.0;
  int alpha = 0;
  bool exact = true;  ///< false when the streaming estimator used a strided subset of the terms
};

/// Exact deviation from an in-memory phase record (SP 1065 formulas, one pass per tau).
/// phase in units of y*s, tau0_s > 0. Returns nullopt when m has no term.
std::optional<double> deviation_phase(std::span<const double> phase, double tau0_s, Kind k, std::size_t m);

/// Phase from rate samples: x_0 = 0, x_{i+1} = x_i + (y_i - y_ref) * tau0 (y_ref removes a bias for
/// numerical accuracy; deviations do not depend on it).
std::vector<double> rate_to_phase(std::span<const double> rate, double tau0_s, double y_ref = 0.0);

/// All-tau overlapping ADEV (oadev) for m = 1 .. max: exact sums; lags up to `direct_max_m` directly,
/// larger ones through FFT correlations over a recursive split of the index triangle, O(N log^2 N).
/// Result index m-1 holds the deviation at m (nullopt-free: size = largest m with a term).
std::vector<double> oadev_all_taus(std::span<const double> phase, double tau0_s, std::size_t direct_max_m = 64);

// ---------------------------------------------------------------------------------------------------
/// Streaming estimator. Feed phase (push_phase) or rate (push_rate) samples block by block; memory is
/// bounded by the options, independent of the record length (rings grow only as far as the data needs).
/// Factors m <= max_exact_m are exact (every overlapping term, phase ring of 2 m + 1 points); for
/// larger m the estimator keeps phase only every s-th point (s a power of two, m/s <= min(max_strided_r,
/// max_exact_m)) and sums the terms starting at multiples of s: an unbiased subset of the overlapping
/// terms (non-overlapping kinds are exact at every m). m is then rounded to a multiple of s.
/// Memory bound: about (d * max_exact_m + 8193) * 8 bytes for the exact ring (d = 2 Allan, 3 Hadamard)
/// plus (d * max_strided_r + 8193) * 8 bytes per stride in use; modified kinds add a window ring per level.
struct StreamOptions {
  Kind kind = Kind::oadev;
  double tau0_s = 1.0;
  std::vector<std::size_t> factors;  ///< requested m (sorted, unique)
  /// 0 = automatic: 2^21 for adev/oadev/hdev/ohdev (every octave tau of records up to 1.6e7 samples is
  /// exact, ring <= 34 MB (Allan) / 50 MB (Hadamard)); 2^15 for mdev/tdev (one window ring per level).
  std::size_t max_exact_m = 0;
  std::size_t max_strided_r = 8192;  ///< lag (in stride units) of the strided levels
  /// Threads for the exact levels (0 = min(2, usable_cores()), the cores this process may run on);
  /// results are identical for any value.
  unsigned threads = 0;
};

class StreamingAllan {
 public:
  explicit StreamingAllan(StreamOptions opt);
  ~StreamingAllan();
  StreamingAllan(StreamingAllan&&) noexcept;
  StreamingAllan& operator=(StreamingAllan&&) noexcept;

  /// Rate samples (units of y). The first sample of the first segment is used as bias reference.
  /// Each push is summed as batches of at most 65 536 points: the same record cut into other pushes
  /// agrees to rounding, not to the last bit (app::allan always cuts at every 65 536th row and at gaps).
  void push_rate(std::span<const double> y);
  void push_rate(double y) { push_rate(std::span<const double>(&y, 1)); }
  /// Phase samples (units of y*s).
  void push_phase(std::span<const double> x);
  /// End of a contiguous segment (a gap follows): no term straddles it; sums are kept and combined.
  void break_segment();

  /// Results for every requested factor that has at least one term (others are listed in skipped()).
  /// Confidence bounds and noise type are filled in (Greenhall EDF, 68.3 %).
  std::vector<TauPoint> results(double confidence = kOneSigmaConfidence) const;
  /// Factors that had no term (record too short), for a message.
  std::vector<std::size_t> skipped() const;
  /// Sample interval used for tau and for scaling phase input (s); may be set after the data when the
  /// rate is only known at the end (mean rate of a file with bursty timestamps).
  void set_tau0(double tau0_s);
  double tau0() const;
  /// Phase points seen (all segments).
  std::uint64_t phase_points() const;
  /// Bytes of state held (rings and accumulators), for the memory claim.
  std::size_t state_bytes() const;

 private:
  struct Impl;
  Impl* impl_;
};

// ---------------------------------------------------------------------------------------------------
// Confidence intervals and noise identification.

/// Greenhall's EDF (Greenhall & Riley 2003, "Uncertainty of stability variances based on finite
/// differences") for difference order d (2 Allan, 3 Hadamard), noise alpha (-4..2), factor m, N phase
/// points. overlapping: stride 1 estimator; modified: MVAR/TVAR.
double edf_greenhall(int alpha, int d, std::size_t m, std::size_t n_phase, bool overlapping, bool modified);
/// Chi-square interval: sigma*sqrt(edf/chi2(1-p/2)), sigma*sqrt(edf/chi2(p/2)), p = 1 - confidence.
void chi2_bounds(double sigma, double edf, double confidence, double& lo, double& hi);

/// How edf_greenhall evaluates the EDF. The 6-argument edf_greenhall uses stable32.
enum class EdfMethod {
  /// The paper's full procedure with J_max = 100, as Stable32 does it: the basic sum while J <= 100,
  /// the asymptotic tables 1-3 (three decimals; or the m' rescaling) beyond.
  stable32,
  /// The basic sum at every J (no table approximation). Same as stable32 while J <= 100; beyond
  /// (overlapping estimators with (d+1) m > 100) it differs by ~1e-3 relative or less.
  exact_sum,
};
double edf_greenhall(int alpha, int d, std::size_t m, std::size_t n_phase, bool overlapping, bool modified,
                     EdfMethod method);

/// Lag-1 autocorrelation noise ID (Riley & Greenhall) from running sums of the d-times differenced
/// series; returns alpha or nullopt when there are too few points (< 30).
struct Lag1Sums {
  std::uint64_t n = 0;
  double s = 0.0, ss = 0.0, s1 = 0.0;  ///< sum z, sum z^2, sum z_i z_{i+1} over adjacent pairs
  double first = 0.0, last = 0.0;
  std::uint64_t pairs = 0;             ///< adjacent pairs (n - 1 minus one per gap)
  double sl = 0.0, sr = 0.0;           ///< sums of the pairs' left and right members
  bool cut = false;  ///< next add() starts a new segment: no pair with the previous value
  void add(double z) {
    if (n > 0 && !cut) { s1 += last * z; sl += last; sr += z; ++pairs; }
    if (n == 0) first = z;
    cut = false;
    s += z; ss += z * z; last = z; ++n;
  }
  /// lag-1 autocorrelation about the mean; nullopt when n < 3 or the variance is zero.
  std::optional<double> r1() const;
};

/// B1 ratio (Barnes): N * (1 - N^mu) / (2 (N-1) (1 - 2^mu)), mu = -alpha-1 (mu=0 handled as limit).
double b1_theory(double n, double mu);

// ---------------------------------------------------------------------------------------------------
// Noise-term fits. Units: those of the deviation (y) and tau in s.
struct NoiseTerm {
  bool valid = false;
  double value = 0.0;   ///< coefficient in y-units * s^p (see below)
  double tau_s = 0.0;   ///< where it was read
  double tau_lo_s = 0.0, tau_hi_s = 0.0;  ///< tau range used
  std::size_t points = 0;
};
/// Q: sigma = sqrt(3) Q / tau (units y*s); N: sigma = N / sqrt(tau) (y*sqrt(s)); B: flicker floor,
/// sigma = sqrt(2 ln 2 / pi) B = 0.664 B (y); K: sigma = K sqrt(tau/3) (y/sqrt(s)).
/// Line readings (IEEE Std 952 style): each term on the tau range where its slope dominates (local
/// log-log slope within +-0.2 of the term's), least squares in log with the slope fixed; N is the
/// line's value at tau = 1 s, K at tau = 3 s, B = min sigma / 0.664 at the minimum.
/// Sum fit: weighted non-negative least squares of sigma^2 = 3Q^2/tau^2 + N^2/tau + 0.4413 B^2 +
/// K^2 tau/3 over all points, weights edf / sigma^4 (the variance of an AVAR estimate is 2 s^4 / edf).
///
/// For OADEV points (detected from their term counts: n_terms + 2 m S is the same for every exact point,
/// S = number of segments) the sum fit is generalized least squares with the full covariance matrix of
/// the AVAR estimates computed from the model itself (oavar_covariance, iterated), plus a relative model
/// error per point (FitOptions::model_error, raised by factors of 1.5 while chi2 exceeds dof + 3 sqrt(2 dof),
/// so a misfit cannot tilt the fit); the sum_*_sd fields then hold 1-sigma uncertainties. Line
/// readings average sigma^2 / tau^(2 slope) weighted by edf (unbiased in sigma^2; a mean of log sigma is
/// biased low by ~1/(2 edf)). Other kinds fall back to diagonal weights (sum_correlated = false).
struct NoiseFit {
  NoiseTerm q, n, b, k;          ///< line readings
  double sum_q = 0.0, sum_n = 0.0, sum_b = 0.0, sum_k = 0.0;  ///< sum-fit coefficients (0 = not needed)
  double sum_tau_lo_s = 0.0, sum_tau_hi_s = 0.0;
  std::size_t sum_points = 0;
  // Added with the correlated fit (0 when not computed or the term is not in the model):
  double sum_q_sd = 0.0, sum_n_sd = 0.0, sum_b_sd = 0.0, sum_k_sd = 0.0;  ///< 1-sigma, same units as the terms
  double sum_chi2 = 0.0;      ///< generalized residual (whitened), expected ~ sum_points - terms
  bool sum_correlated = false;  ///< true: full-covariance GLS was used
  double sum_model_error = 0.0; ///< relative model error used (raised from FitOptions' when chi2 demanded it)
};

struct FitOptions {
  double model_error = 0.005;    ///< relative std added to every AVAR point (start; raised when chi2 demands)
  std::size_t max_points = 48;   ///< more points (e.g. --taus all) are thinned log-uniformly for the GLS
  int iterations = 5;            ///< covariance re-evaluations with the updated model
  bool correlated = true;        ///< false: diagonal weights only (the pre-GLS estimator)
};
NoiseFit fit_noise(const std::vector<TauPoint>& points);
NoiseFit fit_noise(const std::vector<TauPoint>& points, const FitOptions& opt);
/// The sum-fit model at tau (deviation, units y).
double noise_model(const NoiseFit& f, double tau_s);

/// Squared coefficients of the model sigma^2 = 3 q2/tau^2 + n2/tau + (2 ln2/pi) b2 + k2 tau/3 (units as
/// NoiseFit's terms, squared).
struct NoiseSquares {
  double q2 = 0.0, n2 = 0.0, b2 = 0.0, k2 = 0.0;
};
/// Covariance (units y^4) of two overlapping AVAR estimates at factors m1, m2 (tau0_s sample interval)
/// from `segments` contiguous segments of `seg_phase` phase points each, for Gaussian noise with the
/// model's continuous power-law spectrum (white PM, white FM, flicker FM, random-walk FM). Exact
/// quadratic-form result 2 sum_l count(l) R(l)^2 / (4 tau1^2 tau2^2 M1 M2), with R the covariance of the
/// second differences from the phase's generalized autocovariance; long lag ranges are summed by
/// Gauss-Legendre quadrature. Also used for the streaming estimator's strided levels (terms every s-th
/// start, s << m): to leading order in s/m they have the variance of the full overlapping sum.
double oavar_covariance(const NoiseSquares& c, double tau0_s, std::size_t seg_phase, std::size_t segments,
                        std::size_t m1, std::size_t m2);

}  // namespace memsnav::allan
