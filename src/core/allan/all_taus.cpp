// Overlapping ADEV at every m in O(N log^2 N). With L = N - 2m and d_i = x_{i+2m} - 2 x_{i+m} + x_i,
//   sum d_i^2 = sum x_{i+2m}^2 + 4 sum x_{i+m}^2 + sum x_i^2 - 4 S2(m) - 4 S1(m) + 2 A(2m),
// where the square sums come from prefix sums, A(l) is the full-range autocorrelation (one FFT),
// S1(m) = sum_{u < N-2m} x_u x_{u+m} is a correlation over the triangle u + 2m <= N-1 and S2 is S1 of
// the reversed record. The triangle is split recursively into rectangles that lie entirely inside it
// (one FFT cross-correlation each) and small boundary pieces summed directly.
// Accuracy: the phase is detrended first (second differences ignore a line); any m whose result is
// smaller than 1e-8 of the magnitude of the terms it cancels is recomputed directly, so cancellation
// never costs more than ~1e-7 relative.
#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <memory>

#include "memsnav/allan/allan.hpp"

namespace memsnav::allan {
namespace {

struct FftCorr {
  // Cross-correlation c(k) = sum_t a_t b_{t+k}, k in [0, K), with a zero-padded FFT of size n >= len(b).
  std::map<std::size_t, std::pair<fftw_plan, fftw_plan>> plans;
  std::vector<double> ra, rb;
  std::vector<std::complex<double>> fa, fb;
  ~FftCorr() {
    for (auto& [n, p] : plans) { fftw_destroy_plan(p.first); fftw_destroy_plan(p.second); }
  }
  void run(const double* a, std::size_t la, const double* b, std::size_t lb, std::size_t k, double* out) {
    std::size_t n = 1;
    while (n < lb) n *= 2;
    ra.assign(n, 0.0);
    rb.assign(n, 0.0);
    fa.resize(n / 2 + 1);
    fb.resize(n / 2 + 1);
    std::copy(a, a + la, ra.begin());
    std::copy(b, b + lb, rb.begin());
    auto it = plans.find(n);
    if (it == plans.end()) {
      const int ni = static_cast<int>(n);
      fftw_plan f = fftw_plan_dft_r2c_1d(ni, ra.data(), reinterpret_cast<fftw_complex*>(fa.data()), FFTW_ESTIMATE);
      fftw_plan bk = fftw_plan_dft_c2r_1d(ni, reinterpret_cast<fftw_complex*>(fa.data()), ra.data(), FFTW_ESTIMATE);
      it = plans.emplace(n, std::make_pair(f, bk)).first;
    }
    fftw_execute_dft_r2c(it->second.first, ra.data(), reinterpret_cast<fftw_complex*>(fa.data()));
    fftw_execute_dft_r2c(it->second.first, rb.data(), reinterpret_cast<fftw_complex*>(fb.data()));
    for (std::size_t i = 0; i < fa.size(); ++i) fa[i] = std::conj(fa[i]) * fb[i];
    fftw_execute_dft_c2r(it->second.second, reinterpret_cast<fftw_complex*>(fa.data()), ra.data());
    const double inv = 1.0 / static_cast<double>(n);
    for (std::size_t j = 0; j < k; ++j) out[j] += ra[j] * inv;
  }
};

// g[m] += sum_{u in [u0,u1), u + 2m <= n-1} x_u x_{u+m} for m in [m0, m1).
void triangle(const std::vector<double>& x, std::size_t u0, std::size_t u1, std::size_t m0, std::size_t m1,
              std::vector<double>& g, FftCorr& fft) {
  const std::size_t n = x.size();
  if (u0 >= u1 || m0 >= m1) return;
  if (u0 + 2 * m0 > n - 1) return;                         // empty
  if ((u1 - 1) + 2 * (m1 - 1) <= n - 1) {                  // fully inside
    const std::size_t la = u1 - u0, k = m1 - m0;
    if (la * k <= 4096) {
      for (std::size_t m = m0; m < m1; ++m) {
        double s = 0.0;
        for (std::size_t u = u0; u < u1; ++u) s += x[u] * x[u + m];
        g[m] += s;
      }
    } else {
      fft.run(x.data() + u0, la, x.data() + u0 + m0, la + k - 1, k, g.data() + m0);
    }
    return;
  }
  if ((u1 - u0) * (m1 - m0) <= 4096) {                     // small boundary piece: direct
    for (std::size_t m = m0; m < m1; ++m) {
      if (2 * m > n - 1) break;
      const std::size_t ue = std::min(u1, n - 2 * m);
      double s = 0.0;
      for (std::size_t u = u0; u < ue; ++u) s += x[u] * x[u + m];
      g[m] += s;
    }
    return;
  }
  if (u1 - u0 >= 2 * (m1 - m0)) {
    const std::size_t h = u0 + (u1 - u0) / 2;
    triangle(x, u0, h, m0, m1, g, fft);
    triangle(x, h, u1, m0, m1, g, fft);
  } else {
    const std::size_t h = m0 + (m1 - m0) / 2;
    triangle(x, u0, u1, m0, h, g, fft);
    triangle(x, u0, u1, h, m1, g, fft);
  }
}

}  // namespace

std::vector<double> oadev_all_taus(std::span<const double> phase, double tau0_s, std::size_t direct_max_m) {
  const std::size_t n = phase.size();
  const std::size_t top = all_factors(Kind::oadev, n).size();
  std::vector<double> out(top, 0.0);
  if (top == 0) return out;
  // Detrend: subtract the least-squares line (second differences are unchanged).
  std::vector<double> x(phase.begin(), phase.end());
  {
    long double st = 0, sx = 0, stt = 0, stx = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const long double t = static_cast<long double>(i);
      st += t; sx += x[i]; stt += t * t; stx += t * x[i];
    }
    const long double nn = static_cast<long double>(n);
    const long double b = (nn * stx - st * sx) / (nn * stt - st * st);
    const long double a = (sx - b * st) / nn;
    for (std::size_t i = 0; i < n; ++i) x[i] = static_cast<double>(x[i] - a - b * static_cast<long double>(i));
  }
  std::vector<long double> p(n + 1, 0.0L);
  for (std::size_t i = 0; i < n; ++i) p[i + 1] = p[i] + static_cast<long double>(x[i]) * x[i];
  FftCorr fft;
  // full autocorrelation A(l), l < n
  std::vector<double> acf(n, 0.0);
  {
    std::size_t nf = 1;
    while (nf < 2 * n) nf *= 2;
    std::vector<double> pad(nf, 0.0);
    std::copy(x.begin(), x.end(), pad.begin());
    std::fill(acf.begin(), acf.end(), 0.0);
    fft.run(pad.data(), nf, pad.data(), nf, n, acf.data());
  }
  std::vector<double> g1(top + 1, 0.0), g2(top + 1, 0.0);
  const std::size_t mstart = std::min(top + 1, direct_max_m + 1);
  triangle(x, 0, n, mstart, top + 1, g1, fft);
  std::vector<double> xr(x.rbegin(), x.rend());
  triangle(xr, 0, n, mstart, top + 1, g2, fft);
  const auto direct = [&](std::size_t m) {
    const std::size_t l = n - 2 * m;
    double s = 0.0;
    for (std::size_t i = 0; i < l; ++i) {
      const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
      s += d * d;
    }
    return s;
  };
  for (std::size_t m = 1; m <= top; ++m) {
    const std::size_t l = n - 2 * m;
    double sum = 0.0;
    if (m < mstart) {
      sum = direct(m);
    } else {
      const long double q1 = p[n] - p[2 * m], q2 = p[n - m] - p[m], q3 = p[l];
      const long double s = q1 + 4.0L * q2 + q3 - 4.0L * g2[m] - 4.0L * g1[m] + 2.0L * acf[2 * m];
      const long double mag = q1 + 4.0L * q2 + q3 + 4.0L * std::fabs(static_cast<long double>(g2[m])) +
                              4.0L * std::fabs(static_cast<long double>(g1[m])) +
                              2.0L * std::fabs(static_cast<long double>(acf[2 * m]));
      sum = (s > 1e-8L * mag) ? static_cast<double>(s) : direct(m);
    }
    const double tau = static_cast<double>(m) * tau0_s;
    out[m - 1] = std::sqrt(sum / (2.0 * static_cast<double>(l) * tau * tau));
  }
  return out;
}

}  // namespace memsnav::allan
