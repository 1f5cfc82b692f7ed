// Equivalent degrees of freedom (Greenhall & Riley 2003), chi-square bounds, noise-ID helpers.
// Written from the published algorithm: the "basic sum" of squared generalized autocovariances sz(t)
// of the d-th difference filter, evaluated directly (no asymptotic tables): J <= (d+1) * m terms.
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "memsnav/allan/allan.hpp"

namespace memsnav::allan {
namespace {

double sw(double t, int alpha) {
  const double a = std::fabs(t);
  switch (alpha) {
    case 2: return -a;
    case 1: return t == 0.0 ? 0.0 : t * t * std::log(a);
    case 0: return a * a * a;
    case -1: return t == 0.0 ? 0.0 : -std::pow(t, 4) * std::log(a);
    case -2: return -std::pow(a, 5);
    case -3: return t == 0.0 ? 0.0 : std::pow(t, 6) * std::log(a);
    case -4: return std::pow(a, 7);
    default: throw std::invalid_argument("edf: alpha out of range -4..2");
  }
}

// F = infinity is the limit of the unmodified filter for large m.
double sx(double t, double f, int alpha) {
  if (std::isinf(f)) return sw(t, alpha + 2);
  return f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha));
}

double sz(double t, double f, int alpha, int d) {
  switch (d) {
    case 1: return 2.0 * sx(t, f, alpha) - sx(t - 1, f, alpha) - sx(t + 1, f, alpha);
    case 2:
      return 6.0 * sx(t, f, alpha) - 4.0 * (sx(t - 1, f, alpha) + sx(t + 1, f, alpha)) + sx(t - 2, f, alpha) +
             sx(t + 2, f, alpha);
    case 3:
      return 20.0 * sx(t, f, alpha) - 15.0 * (sx(t - 1, f, alpha) + sx(t + 1, f, alpha)) +
             6.0 * (sx(t - 2, f, alpha) + sx(t + 2, f, alpha)) - (sx(t - 3, f, alpha) + sx(t + 3, f, alpha));
    default: throw std::invalid_argument("edf: d must be 1..3");
  }
}

double basic_sum(double jj, double mm, double s, double f, int alpha, int d) {
  const double z0 = sz(0.0, f, alpha, d);
  double sum = z0 * z0;
  const double zj = sz(jj / s, f, alpha, d);
  sum += (1.0 - jj / mm) * zj * zj;
  const auto jn = static_cast<long long>(jj);
  for (long long j = 1; j < jn; ++j) {
    const double jd = static_cast<double>(j);
    const double z = sz(jd / s, f, alpha, d);
    sum += 2.0 * (1.0 - jd / mm) * z * z;
  }
  return sum;
}

}  // namespace

double edf_greenhall(int alpha, int d, std::size_t m_in, std::size_t n_in, bool overlapping, bool modified) {
  const double m = static_cast<double>(m_in);
  const double n = static_cast<double>(n_in);
  const double f = modified ? 1.0 : m;          // filter factor
  const double s = overlapping ? m : 1.0;       // stride factor
  const double l = m / f + m * d;               // filter length in phase samples
  if (n < l) return 0.0;
  const double mm = 1.0 + std::floor(s * (n - l) / m);
  const double jj = std::min(mm, (d + 1) * s);
  constexpr double kJmax = 100.0;
  const double r = mm / s;
  if (alpha == 2 && !modified) {
    // Unmodified variance, white PM: closed form.
    const double binom4d2d = std::tgamma(4.0 * d + 1) / std::pow(std::tgamma(2.0 * d + 1), 2);
    const double binom2dd = std::tgamma(2.0 * d + 1) / std::pow(std::tgamma(d + 1.0), 2);
    const double inv = (binom4d2d / (binom2dd * binom2dd) - (d / 2.0) / r) / mm;
    return inv > 0 ? 1.0 / inv : 0.0;
  }
  double fe = f;
  if (!modified && alpha <= 0) fe = (m * (d + 1) <= kJmax) ? m : std::numeric_limits<double>::infinity();
  // Direct basic sum (exact; Greenhall's tables approximate it for J > 100). For very long filters
  // the sum is a Riemann sum in t = j / S: evaluate it with S, M, J scaled down by the same factor
  // (r = M / S kept), which is what Greenhall's m' substitution does.
  double ss = s, m2 = mm, j2 = jj;
  constexpr double kJdirect = 20000.0;
  if (jj > kJdirect) {
    const double c = jj / kJdirect;
    ss = s / c;
    m2 = mm / c;
    j2 = std::floor(std::min(m2, (d + 1) * ss));
  }
  const double z0 = sz(0.0, fe, alpha, d);
  const double inv = basic_sum(j2, m2, ss, fe, alpha, d) / (z0 * z0 * m2);
  return inv > 0.0 ? 1.0 / inv : 0.0;
}

void chi2_bounds(double sigma, double edf, double confidence, double& lo, double& hi) {
  lo = hi = 0.0;
  if (!(edf > 0.0) || !(sigma > 0.0)) return;
  const boost::math::chi_squared dist(edf);
  const double p = 1.0 - confidence;
  lo = sigma * std::sqrt(edf / boost::math::quantile(dist, 1.0 - p / 2.0));
  hi = sigma * std::sqrt(edf / boost::math::quantile(dist, p / 2.0));
}

std::optional<double> Lag1Sums::r1() const {
  if (n < 3) return std::nullopt;
  const double nd = static_cast<double>(n);
  const double mean = s / nd;
  const double var = ss - nd * mean * mean;
  if (!(var > 0.0)) return std::nullopt;
  // sum_{i<n-1} (z_i - mu)(z_{i+1} - mu) = s1 - mu (2 s - first - last) + (n-1) mu^2
  const double cov = s1 - mean * (2.0 * s - first - last) + (nd - 1.0) * mean * mean;
  return cov / var;
}

double b1_theory(double n, double mu) {
  if (std::fabs(mu) < 1e-12) return n * std::log(n) / (2.0 * (n - 1.0) * std::log(2.0));
  return n * (1.0 - std::pow(n, mu)) / (2.0 * (n - 1.0) * (1.0 - std::pow(2.0, mu)));
}

}  // namespace memsnav::allan
