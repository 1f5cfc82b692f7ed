// Noise-term fits on an Allan deviation curve (see allan.hpp for the model and units).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "memsnav/allan/allan.hpp"

namespace memsnav::allan {
namespace {

constexpr double kFlicker = 0.66428;  // sqrt(2 ln 2 / pi)

// Longest contiguous run of points whose local slopes are within tol of `slope`; returns [i0, i1].
bool slope_run(const std::vector<TauPoint>& p, double slope, double tol, std::size_t& i0, std::size_t& i1) {
  const std::size_t n = p.size();
  if (n < 2) return false;
  std::size_t best_len = 0, cur_start = 0;
  bool in = false;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double sl = std::log(p[i + 1].dev / p[i].dev) / std::log(p[i + 1].tau_s / p[i].tau_s);
    const bool ok = std::fabs(sl - slope) <= tol;
    if (ok && !in) { cur_start = i; in = true; }
    if (in && (!ok || i + 2 == n)) {
      const std::size_t end = ok ? i + 1 : i;  // last point index of the run
      if (end + 1 - cur_start > best_len) { best_len = end + 1 - cur_start; i0 = cur_start; i1 = end; }
      in = false;
    }
  }
  return best_len >= 3;  // a slope read off fewer than three points is noise
}

NoiseTerm line_term(const std::vector<TauPoint>& p, double slope, double read_tau, double factor) {
  NoiseTerm t;
  std::size_t i0 = 0, i1 = 0;
  if (!slope_run(p, slope, 0.2, i0, i1)) return t;
  // log sigma = c + slope log tau, fixed slope: c = weighted mean of log sigma - slope log tau.
  double sw = 0.0, sc = 0.0;
  for (std::size_t i = i0; i <= i1; ++i) {
    const double w = std::max(p[i].edf, 1.0);
    sw += w;
    sc += w * (std::log(p[i].dev) - slope * std::log(p[i].tau_s));
  }
  const double c = sc / sw;
  t.valid = true;
  t.tau_s = read_tau;
  t.value = std::exp(c + slope * std::log(read_tau)) * factor;
  t.tau_lo_s = p[i0].tau_s;
  t.tau_hi_s = p[i1].tau_s;
  t.points = i1 - i0 + 1;
  return t;
}

}  // namespace

double noise_model(const NoiseFit& f, double tau) {
  const double v = 3.0 * f.sum_q * f.sum_q / (tau * tau) + f.sum_n * f.sum_n / tau +
                   kFlicker * kFlicker * f.sum_b * f.sum_b + f.sum_k * f.sum_k * tau / 3.0;
  return std::sqrt(v);
}

NoiseFit fit_noise(const std::vector<TauPoint>& pts) {
  NoiseFit f;
  std::vector<TauPoint> p;
  for (const auto& t : pts)
    if (t.dev > 0.0 && std::isfinite(t.dev)) p.push_back(t);
  if (p.size() < 2) return f;
  f.q = line_term(p, -1.0, 1.0, 1.0 / std::sqrt(3.0));  // sigma = sqrt(3) Q / tau: Q = sigma(1) / sqrt(3)
  f.n = line_term(p, -0.5, 1.0, 1.0);
  f.k = line_term(p, 0.5, 3.0, 1.0);
  if (f.q.valid) f.q.tau_s = 1.0;
  // Bias instability: the minimum, provided it is an interior minimum (curve turns up or flattens).
  std::size_t imin = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].dev < p[imin].dev) imin = i;
  if (imin > 0 && imin + 1 < p.size()) {  // a minimum at either end is no flicker floor
    f.b.valid = true;
    f.b.value = p[imin].dev / kFlicker;
    f.b.tau_s = p[imin].tau_s;
    f.b.tau_lo_s = f.b.tau_hi_s = p[imin].tau_s;
    f.b.points = 1;
  }

  // Sum fit: non-negative weighted least squares in (Q^2, N^2, B^2, K^2), all 15 active subsets.
  // Weights 1/std of each AVAR estimate, iterated with the model value in place of the measured one
  // (weights from the measured values would favour the points that happen to fall low).
  const std::size_t n = p.size();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector4d best_c = Eigen::Vector4d::Zero();
  for (int iter = 0; iter < 4; ++iter) {
    Eigen::MatrixXd a(n, 4);
    Eigen::VectorXd y(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double tau = p[i].tau_s;
      const double s2 = p[i].dev * p[i].dev;
      double ref = s2;
      if (iter > 0) {
        ref = 3.0 * best_c(0) / (tau * tau) + best_c(1) / tau + kFlicker * kFlicker * best_c(2) + best_c(3) * tau / 3.0;
        if (!(ref > 0.0)) ref = s2;
      }
      // EDF capped at 200: the four-term model is never exact, and uncapped the shortest taus
      // (EDF ~1e5) would decide the fit alone.
      const double w = std::sqrt(std::clamp(p[i].edf, 1.0, 200.0) / 2.0) / ref;
      const auto r = static_cast<Eigen::Index>(i);
      a(r, 0) = w * 3.0 / (tau * tau);
      a(r, 1) = w / tau;
      a(r, 2) = w * kFlicker * kFlicker;
      a(r, 3) = w * tau / 3.0;
      y(r) = w * s2;
    }
    double it_best = std::numeric_limits<double>::infinity();
    Eigen::Vector4d it_c = Eigen::Vector4d::Zero();
    for (int mask = 1; mask < 16; ++mask) {
      std::vector<Eigen::Index> cols;
      for (int j = 0; j < 4; ++j)
        if (mask & (1 << j)) cols.push_back(j);
      if (cols.size() > n) continue;
      Eigen::MatrixXd as(n, static_cast<Eigen::Index>(cols.size()));
      for (std::size_t j = 0; j < cols.size(); ++j) as.col(static_cast<Eigen::Index>(j)) = a.col(cols[j]);
      const Eigen::VectorXd c = as.colPivHouseholderQr().solve(y);
      if ((c.array() <= 0.0).any()) continue;
      const double res = (as * c - y).squaredNorm();
      if (res < it_best) {
        it_best = res;
        it_c.setZero();
        for (std::size_t j = 0; j < cols.size(); ++j) it_c(cols[j]) = c(static_cast<Eigen::Index>(j));
      }
    }
    if (!std::isfinite(it_best)) break;
    best = it_best;
    best_c = it_c;
  }
  if (std::isfinite(best)) {
    f.sum_q = std::sqrt(best_c(0));
    f.sum_n = std::sqrt(best_c(1));
    f.sum_b = std::sqrt(best_c(2));
    f.sum_k = std::sqrt(best_c(3));
    f.sum_tau_lo_s = p.front().tau_s;
    f.sum_tau_hi_s = p.back().tau_s;
    f.sum_points = n;
  }
  return f;
}

}  // namespace memsnav::allan
