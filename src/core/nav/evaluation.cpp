#include "memsnav/nav/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::nav {

namespace {

// Angle wrapped to (-pi, pi], rad.
double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * units::kPi);
  return a <= -units::kPi ? a + 2.0 * units::kPi : a;
}

double wrap_180(double deg) { return units::rad_to_deg(wrap_pi(units::deg_to_rad(deg))); }

// Least-squares slope of y against x (same size, >= 2 points, x not all equal), y per x.
std::optional<double> slope(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0.0)) return std::nullopt;
  return sxy / sxx;
}

}  // namespace

double distance_travelled_m(const std::vector<Eigen::Vector3d>& p) {
  double d = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) d += (p[i] - p[i - 1]).norm();
  return d;
}

double distance_travelled_xy_m(const std::vector<Eigen::Vector3d>& p) {
  double d = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) d += (p[i] - p[i - 1]).head<2>().norm();
  return d;
}

ReturnToStart return_to_start(const std::vector<Eigen::Vector3d>& p) {
  if (p.empty()) throw std::invalid_argument("return_to_start: empty track");
  ReturnToStart r;
  const Eigen::Vector3d e = p.back() - p.front();
  r.error_m = e.norm();
  r.error_xy_m = e.head<2>().norm();
  r.distance_m = distance_travelled_m(p);
  if (r.distance_m > 0.0) r.percent_of_distance = 100.0 * r.error_m / r.distance_m;
  return r;
}

Eigen::Vector3d interpolate_between(std::int64_t t0_ns, const Eigen::Vector3d& p0_nb_n, std::int64_t t1_ns,
                                    const Eigen::Vector3d& p1_nb_n, std::int64_t at_ns) {
  const double w = static_cast<double>(at_ns - t0_ns) / static_cast<double>(t1_ns - t0_ns);
  return ((1.0 - w) * p0_nb_n + w * p1_nb_n).eval();
}

std::optional<Eigen::Vector3d> interpolate_track(std::span<const std::int64_t> t_ns,
                                                 std::span<const Eigen::Vector3d> p_nb_n, std::int64_t at_ns) {
  if (t_ns.size() != p_nb_n.size()) throw std::invalid_argument("interpolate_track: times and positions differ in size");
  if (t_ns.empty() || at_ns < t_ns.front() || at_ns > t_ns.back()) return std::nullopt;
  // The last sample at or before at_ns; when it is before, the next one is after (at_ns <= back).
  const auto j = static_cast<std::size_t>(std::upper_bound(t_ns.begin(), t_ns.end(), at_ns) - t_ns.begin()) - 1;
  if (t_ns[j] == at_ns) return p_nb_n[j];
  return interpolate_between(t_ns[j], p_nb_n[j], t_ns[j + 1], p_nb_n[j + 1], at_ns);
}

PairedTracks pair_tracks(const std::vector<std::int64_t>& est_t, const std::vector<Eigen::Vector3d>& est_p,
                         const std::vector<std::int64_t>& ref_t, const std::vector<Eigen::Vector3d>& ref_p) {
  if (est_t.size() != est_p.size() || ref_t.size() != ref_p.size())
    throw std::invalid_argument("pair_tracks: times and positions differ in size");
  PairedTracks out;
  for (std::size_t i = 0; i < ref_t.size(); ++i) {
    const auto p = interpolate_track(est_t, est_p, ref_t[i]);
    if (!p) continue;
    out.est.push_back(*p);
    out.ref.push_back(ref_p[i]);
    out.t_ns.push_back(ref_t[i]);
    out.index.push_back(i);
  }
  return out;
}

Armse2d armse_2d(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                 double align_distance_m) {
  if (est.size() != ref.size()) throw std::invalid_argument("armse_2d: estimate and reference differ in size");
  if (est.empty()) throw std::invalid_argument("armse_2d: no points");
  Armse2d r;
  r.points = est.size();
  const Eigen::Vector2d e0 = est.front().head<2>(), g0 = ref.front().head<2>();
  for (std::size_t i = 0; i < est.size(); ++i) {
    if ((est[i].head<2>() - e0).norm() >= align_distance_m) {
      r.align_index = i;
      r.aligned = true;
      break;
    }
  }
  if (r.aligned) {
    const Eigen::Vector2d e = est[r.align_index].head<2>() - e0, g = ref[r.align_index].head<2>() - g0;
    r.rotation_rad = wrap_pi(std::atan2(g.y(), g.x()) - std::atan2(e.y(), e.x()));
  }
  const double c = std::cos(r.rotation_rad), s = std::sin(r.rotation_rad);
  double sum = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const Eigen::Vector2d e = est[i].head<2>() - e0;
    const Eigen::Vector2d rot(c * e.x() - s * e.y(), s * e.x() + c * e.y());
    const Eigen::Vector2d d = rot - (ref[i].head<2>() - g0);
    sum += std::sqrt(d.squaredNorm() / 2.0);
    if (i + 1 == est.size()) r.final_error_xy_m = d.norm();
  }
  r.armse_m = sum / static_cast<double>(est.size());
  return r;
}

std::optional<double> still_heading_drift_deg_per_min(const std::vector<std::int64_t>& t_ns,
                                                      const std::vector<double>& yaw_deg,
                                                      const std::vector<bool>& still, double min_still_s) {
  if (t_ns.size() != yaw_deg.size() || t_ns.size() != still.size())
    throw std::invalid_argument("still_heading_drift_deg_per_min: sizes differ");
  double change_deg = 0.0, time_s = 0.0;
  for (std::size_t i = 1; i < t_ns.size(); ++i) {
    if (!still[i] || !still[i - 1]) continue;
    change_deg += wrap_180(yaw_deg[i] - yaw_deg[i - 1]);
    time_s += static_cast<double>(t_ns[i] - t_ns[i - 1]) * 1e-9;
  }
  if (!(time_s >= min_still_s) || !(time_s > 0.0)) return std::nullopt;
  return change_deg / time_s * 60.0;
}

std::optional<double> course_drift_deg_per_min(const std::vector<std::int64_t>& t_ns,
                                               const std::vector<Eigen::Vector3d>& est,
                                               const std::vector<Eigen::Vector3d>& ref, double min_distance_m) {
  if (t_ns.size() != est.size() || t_ns.size() != ref.size())
    throw std::invalid_argument("course_drift_deg_per_min: sizes differ");
  if (t_ns.empty()) return std::nullopt;
  std::vector<double> t_min, err_deg;
  double prev = 0.0;
  for (std::size_t i = 0; i < t_ns.size(); ++i) {
    const Eigen::Vector2d g = ref[i].head<2>() - ref.front().head<2>();
    const Eigen::Vector2d e = est[i].head<2>() - est.front().head<2>();
    if (g.norm() < min_distance_m || e.norm() == 0.0) continue;
    double a = units::rad_to_deg(wrap_pi(std::atan2(e.y(), e.x()) - std::atan2(g.y(), g.x())));
    if (!err_deg.empty()) a = prev + wrap_180(a - prev);  // unwrap
    prev = a;
    t_min.push_back(static_cast<double>(t_ns[i] - t_ns.front()) * 1e-9 / 60.0);
    err_deg.push_back(a);
  }
  return slope(t_min, err_deg);
}

double quantile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) throw std::invalid_argument("quantile_sorted: no values");
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("quantile_sorted: q must be in [0, 1]");
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double w = pos - static_cast<double>(lo);
  return v[lo] + w * (v[hi] - v[lo]);
}

Stats table_stats(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return std::isnan(x); }), values.end());
  Stats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double x : values) sum += x;
  s.mean = sum / static_cast<double>(values.size());
  s.median = quantile_sorted(values, 0.5);
  s.p95 = quantile_sorted(values, 0.95);
  s.min = values.front();
  s.max = values.back();
  return s;
}

}  // namespace memsnav::nav
