#include "memsnav/calib/rate_table.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "memsnav/core/error.hpp"

namespace memsnav::calib {

std::vector<RatePlateau> detect_rate_plateaus(const std::vector<double>& t, const std::vector<double>& y,
                                              const PlateauOptions& opt) {
  const std::string& src = opt.source_name;
  const std::size_t n = y.size();
  if (t.size() != n) throw InputError(src, 0, "", "time and output columns differ in length");
  if (n < 10) throw InputError(src, 0, "", "recording too short for plateau detection (< 10 samples)");
  for (std::size_t i = 1; i < n; ++i)
    if (!(t[i] > t[i - 1])) throw InputError(src, 0, "t_s", "timestamps not increasing at sample " + std::to_string(i));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(y[i])) throw InputError(src, 0, "", "non-finite output at sample " + std::to_string(i));
  const double T = (t.back() - t.front()) / static_cast<double>(n - 1);
  const auto w = static_cast<std::size_t>(std::max(3.0, std::round(opt.window_s / T)));
  const std::size_t half = w / 2;
  std::vector<double> s1(n + 1, 0.0), s2(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = y[i] - y[0];
    s1[i + 1] = s1[i] + v;
    s2[i + 1] = s2[i] + v * v;
  }
  std::vector<double> sd(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(n, i + half + 1);
    const double k = static_cast<double>(hi - lo);
    const double m = (s1[hi] - s1[lo]) / k;
    sd[i] = std::sqrt(std::max(0.0, ((s2[hi] - s2[lo]) / k - m * m) * k / std::max(k - 1.0, 1.0)));
  }
  double floor = opt.noise_floor;
  if (!(floor > 0.0)) {
    std::vector<double> s = sd;
    const auto q = s.begin() + static_cast<std::ptrdiff_t>(n / 5);
    std::nth_element(s.begin(), q, s.end());
    floor = *q;
  }
  if (!(floor > 0.0)) floor = 1e-12;  // quantised constant output: any change is a transition
  const double thr = opt.threshold_multiplier * floor;
  const double merge = opt.merge_tolerance > 0.0 ? opt.merge_tolerance : 5.0 * floor;
  const auto min_len = static_cast<std::size_t>(std::max(2.0, std::round(opt.min_duration_s / T)));
  const auto trim = static_cast<std::size_t>(std::round(opt.trim_s / T));
  std::vector<RatePlateau> out;
  auto finish = [&](RatePlateau& p) {
    const auto& iv = p.interval;
    double m = 0.0;
    for (std::size_t i = iv.begin; i < iv.end; ++i) m += y[i];
    m /= static_cast<double>(iv.size());
    double v = 0.0;
    for (std::size_t i = iv.begin; i < iv.end; ++i) v += (y[i] - m) * (y[i] - m);
    p.mean = m;
    p.std = std::sqrt(v / static_cast<double>(std::max<std::size_t>(iv.size() - 1, 1)));
    p.t_begin_s = t[iv.begin];
    p.t_end_s = t[iv.end - 1];
  };
  std::size_t i = 0;
  while (i < n) {
    while (i < n && sd[i] >= thr) ++i;
    const std::size_t b = i;
    while (i < n && sd[i] < thr) ++i;
    if (i - b >= min_len + 2 * trim) {
      RatePlateau p;
      p.interval = {b + trim, i - trim};
      finish(p);
      if (!out.empty() && std::abs(out.back().mean - p.mean) < merge) {
        out.back().interval.end = p.interval.end;  // a brief disturbance inside one plateau
        finish(out.back());
      } else {
        out.push_back(p);
      }
    }
  }
  return out;
}

void assign_rates(std::vector<RatePlateau>& p, const std::vector<double>& rates, const std::string& src) {
  if (rates.size() != p.size()) {
    std::ostringstream os;
    os << rates.size() << " commanded rates given but " << p.size() << " plateaus detected:";
    for (const auto& q : p) os << " [" << q.t_begin_s << "-" << q.t_end_s << " s, mean " << q.mean << "]";
    os << "; adjust --rates or the plateau options (--min-plateau-s, --threshold-multiplier)";
    throw InputError(src, 0, "rates", os.str());
  }
  for (std::size_t i = 0; i < p.size(); ++i) p[i].rate_radps = rates[i];
}

void assign_rates_nominal(std::vector<RatePlateau>& p, double sf, double step, double zero, const std::string& src) {
  if (p.empty()) throw InputError(src, 0, "", "no plateaus detected");
  if (!(std::abs(sf) > 0.0) || !(step > 0.0))
    throw InputError(src, 0, "", "nominal sensitivity and rate step must be non-zero to assign rates");
  std::size_t z = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (std::abs(p[i].mean - zero) < std::abs(p[z].mean - zero)) z = i;
  for (auto& q : p) q.rate_radps = step * std::round((q.mean - p[z].mean) / sf / step);
}

namespace {
// Least squares y = X c; returns c, throws when X is rank deficient.
Eigen::VectorXd lsq(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::string& src, const std::string& what) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < X.cols()) throw InputError(src, 0, "", what);
  return qr.solve(y);
}
}  // namespace

RateTableResult fit_rate_table(const std::vector<double>& rate, const std::vector<double>& out,
                               const std::vector<double>& f, double fs, const std::string& src) {
  const std::size_t n = rate.size();
  if (out.size() != n || (!f.empty() && f.size() != n))
    throw InputError(src, 0, "", "rates, outputs and specific forces differ in count");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(rate[i]) || !std::isfinite(out[i]))
      throw InputError(src, 0, "", "plateau " + std::to_string(i) + " has no commanded rate or a non-finite mean");
  RateTableResult r;
  r.has_g = !f.empty();
  const Eigen::Index cols = r.has_g ? 3 : 2;
  Eigen::MatrixXd X(static_cast<Eigen::Index>(n), cols);
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    X(k, 0) = 1.0;
    X(k, 1) = rate[i];
    if (r.has_g) X(k, 2) = f[i];
    y(k) = out[i];
  }
  const Eigen::VectorXd c =
      lsq(X, y, src, r.has_g ? "rates and specific forces cannot be separated: need at least two distinct rates and "
                               "a change of tilt/acceleration that is not proportional to the rate"
                             : "need at least two plateaus at distinct commanded rates");
  r.bias = c(0);
  r.sf_per_radps = c(1);
  if (r.has_g) {
    r.g_sensitivity_per_mps2 = c(2);
    r.g_sensitivity_radps_per_mps2 = c(2) / c(1);
  }
  r.full_scale_radps = fs;
  if (!(fs > 0.0))
    for (double v : rate) r.full_scale_radps = std::max(r.full_scale_radps, std::abs(v));
  // Asymmetry: one joint fit y = b + SF+ max(r,0) + SF- min(r,0) [+ G f]; when both sides are present
  // its G replaces the symmetric one (an unmodelled asymmetry would otherwise leak into G).
  {
    int npos = 0, nneg = 0;
    for (double v : rate) {
      if (v > 0.0) ++npos;
      if (v < 0.0) ++nneg;
    }
    if (npos > 0 && nneg > 0) {
      Eigen::MatrixXd Xa(static_cast<Eigen::Index>(n), cols + 1);
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        Xa(k, 0) = 1.0;
        Xa(k, 1) = std::max(rate[i], 0.0);
        Xa(k, 2) = std::min(rate[i], 0.0);
        if (r.has_g) Xa(k, 3) = f[i];
      }
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xa);
      if (qr.rank() == Xa.cols() && static_cast<Eigen::Index>(n) > Xa.cols()) {
        const Eigen::VectorXd ca = qr.solve(y);
        r.sf_pos_per_radps = ca(1);
        r.sf_neg_per_radps = ca(2);
        r.asymmetry_pct = (ca(1) - ca(2)) / r.sf_per_radps * 100.0;
        if (r.has_g) {
          r.g_sensitivity_per_mps2 = ca(3);
          r.g_sensitivity_radps_per_mps2 = ca(3) / r.sf_per_radps;
        }
      }
    }
  }
  const Eigen::VectorXd res = y - X * c;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = res(static_cast<Eigen::Index>(i));
    r.rate_radps.push_back(rate[i]);
    r.output.push_back(out[i]);
    r.residual.push_back(e);
    const double pct = e / (std::abs(r.sf_per_radps) * r.full_scale_radps) * 100.0;
    r.linearity_pct_fs.push_back(pct);
    r.max_nonlinearity_pct_fs = std::max(r.max_nonlinearity_pct_fs, std::abs(pct));
    ss += e * e;
  }
  r.rms_residual = std::sqrt(ss / static_cast<double>(n));
  return r;
}

}  // namespace memsnav::calib
