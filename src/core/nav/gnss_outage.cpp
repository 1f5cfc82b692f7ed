#include "memsnav/nav/gnss_outage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "memsnav/nav/evaluation.hpp"

namespace memsnav::nav::gnss {

namespace {

constexpr double kNsPerS = 1e9;

double to_s(std::int64_t t_ns) { return static_cast<double>(t_ns) / kNsPerS; }

void check_track(std::span<const std::int64_t> t_ns, std::span<const Eigen::Vector3d> p) {
  if (t_ns.size() != p.size()) throw std::invalid_argument("trajectory: time and position counts differ");
  for (std::size_t i = 1; i < t_ns.size(); ++i)
    if (t_ns[i] <= t_ns[i - 1]) throw std::invalid_argument("trajectory: times must strictly increase");
}

double sigma_h(const PositionFix& f) { return std::hypot(f.sigma_m.x(), f.sigma_m.y()); }

void summarise(OutageReport& rep) {
  double sum = 0.0, sum2 = 0.0;
  for (const auto& e : rep.outages) {
    sum += e.horizontal_error_m;
    sum2 += e.horizontal_error_m * e.horizontal_error_m;
    rep.max_m = std::max(rep.max_m, e.horizontal_error_m);
  }
  if (!rep.outages.empty()) {
    const auto n = static_cast<double>(rep.outages.size());
    rep.mean_m = sum / n;
    rep.rms_m = std::sqrt(sum2 / n);
  }
}

}  // namespace

void validate(const OutageSchedule& s) {
  if (!std::isfinite(s.origin_s) || !std::isfinite(s.first_outage_s) || !std::isfinite(s.outage_s) ||
      !std::isfinite(s.between_s) || std::isnan(s.last_s))
    throw std::invalid_argument("outage schedule: times must be finite");
  if (s.first_outage_s < 0.0 || s.outage_s < 0.0 || s.between_s < 0.0)
    throw std::invalid_argument("outage schedule: lengths must not be negative");
  if (s.outage_s > 0.0 && s.between_s <= 0.0)
    throw std::invalid_argument("outage schedule: GNSS time between outages must be positive");
}

OutageSchedule publisher_schedule(double first_fix_s, double last_fix_s, double outage_s) {
  OutageSchedule s;
  s.origin_s = first_fix_s;
  s.first_outage_s = 25.0;
  s.outage_s = outage_s;
  s.between_s = 2.0 * outage_s;
  s.last_s = last_fix_s - 45.0;
  return s;
}

bool fix_in_use(const OutageSchedule& s, double t_s) {
  if (s.outage_s <= 0.0) return true;
  const double start = s.origin_s + s.first_outage_s;
  if (t_s < start || t_s >= s.last_s) return true;
  const double period = s.outage_s + s.between_s;
  const double phase = std::fmod(t_s - start, period);
  return phase >= s.outage_s;
}

std::vector<Outage> outages(const OutageSchedule& s, double until_s) {
  validate(s);
  std::vector<Outage> out;
  if (s.outage_s <= 0.0) return out;
  const double period = s.outage_s + s.between_s;
  for (double start = s.origin_s + s.first_outage_s; start < until_s && start < s.last_s; start += period) {
    out.push_back({start, std::min(start + s.outage_s, s.last_s)});
  }
  return out;
}

std::vector<PositionFix> fixes_in_use(const OutageSchedule& s, std::span<const PositionFix> fixes) {
  std::vector<PositionFix> out;
  out.reserve(fixes.size());
  for (const auto& f : fixes)
    if (fix_in_use(s, to_s(f.t_ns))) out.push_back(f);
  return out;
}

std::optional<Eigen::Vector3d> reference_at(std::span<const PositionFix> reference, std::int64_t at_ns,
                                            double max_gap_s, double* sigma_h_m) {
  const auto it = std::lower_bound(reference.begin(), reference.end(), at_ns,
                                   [](const PositionFix& f, std::int64_t t) { return f.t_ns < t; });
  if (it == reference.end()) return std::nullopt;
  const auto max_gap_ns = static_cast<double>(max_gap_s) * kNsPerS;
  if (it->t_ns == at_ns) {
    if (sigma_h_m != nullptr) *sigma_h_m = sigma_h(*it);
    return it->p_nb_n;
  }
  if (it == reference.begin()) return std::nullopt;
  const PositionFix& a = *(it - 1);
  const PositionFix& b = *it;
  if (static_cast<double>(at_ns - a.t_ns) > max_gap_ns || static_cast<double>(b.t_ns - at_ns) > max_gap_ns)
    return std::nullopt;
  if (sigma_h_m != nullptr) *sigma_h_m = std::max(sigma_h(a), sigma_h(b));
  return interpolate_between(a.t_ns, a.p_nb_n, b.t_ns, b.p_nb_n, at_ns);
}

OutageReport outage_end_errors(const OutageSchedule& s, std::span<const std::int64_t> t_ns,
                               std::span<const Eigen::Vector3d> p_nb_n, std::span<const PositionFix> reference,
                               double max_ref_gap_s) {
  check_track(t_ns, p_nb_n);
  OutageReport rep;
  if (t_ns.empty() || reference.empty()) return rep;
  for (const Outage& o : outages(s, to_s(t_ns.back()))) {
    // The last sample strictly before the end: the fix at the end may already have corrected later ones.
    const auto end_ns = static_cast<std::int64_t>(std::llround(o.end_s * kNsPerS));
    const auto it = std::lower_bound(t_ns.begin(), t_ns.end(), end_ns);
    if (it == t_ns.begin() || it == t_ns.end()) continue;
    const auto i = static_cast<std::size_t>(it - t_ns.begin()) - 1;
    if (to_s(t_ns[i]) < o.start_s) continue;
    double sh = 0.0;
    const auto ref = reference_at(reference, t_ns[i], max_ref_gap_s, &sh);
    if (!ref) continue;
    OutageError e;
    e.outage = o;
    e.t_eval_s = to_s(t_ns[i]);
    e.horizontal_error_m = (p_nb_n[i].head<2>() - ref->head<2>()).norm();
    e.ref_sigma_h_m = sh;
    e.duration_s = o.end_s - o.start_s;
    rep.outages.push_back(e);
  }
  summarise(rep);
  return rep;
}

TrackVsFixes track_vs_fixes(std::span<const std::int64_t> t_ns, std::span<const Eigen::Vector3d> p_nb_n,
                            std::span<const PositionFix> fixes) {
  check_track(t_ns, p_nb_n);
  TrackVsFixes out;
  std::vector<double> sigmas;
  double sum2 = 0.0;
  std::size_t in1 = 0, in2 = 0, in3 = 0;
  for (const auto& f : fixes) {
    const auto p = interpolate_track(t_ns, p_nb_n, f.t_ns);
    if (!p) continue;
    const double e = (p->head<2>() - f.p_nb_n.head<2>()).norm();
    const double sh = sigma_h(f);
    ++out.fixes;
    sum2 += e * e;
    out.max_horizontal_m = std::max(out.max_horizontal_m, e);
    sigmas.push_back(sh);
    if (e <= sh) ++in1;
    if (e <= 2.0 * sh) ++in2;
    if (e <= 3.0 * sh) ++in3;
  }
  if (out.fixes == 0) return out;
  const auto n = static_cast<double>(out.fixes);
  out.rms_horizontal_m = std::sqrt(sum2 / n);
  std::nth_element(sigmas.begin(), sigmas.begin() + static_cast<std::ptrdiff_t>(sigmas.size() / 2), sigmas.end());
  out.median_sigma_h_m = sigmas[sigmas.size() / 2];
  out.within_1sigma = static_cast<double>(in1) / n;
  out.within_2sigma = static_cast<double>(in2) / n;
  out.within_3sigma = static_cast<double>(in3) / n;
  return out;
}

Eigen::Vector3d FrameAligner::to_reference(const Eigen::Vector3d& p_n) const { return R_ * p_n + t_; }
Eigen::Vector3d FrameAligner::to_nav(const Eigen::Vector3d& p_ref) const { return R_.transpose() * (p_ref - t_); }

std::optional<PositionFix> FrameAligner::push(const PositionFix& f_ref, const Eigen::Vector3d& p_nav_n) {
  if (!started_) {
    started_ = true;
    first_ref_ = f_ref.p_nb_n;
    t_ = f_ref.p_nb_n - p_nav_n;  // the navigator starts where the first fix is
  }
  if (!aligned_) {
    if (!left_ && (f_ref.p_nb_n - first_ref_).head<2>().norm() < cfg_.still_radius_m) {
      anchor_ref_ = f_ref.p_nb_n;
      anchor_nav_ = to_nav(f_ref.p_nb_n);  // where this fix puts the navigator
      PositionFix f = f_ref;
      f.p_nb_n = anchor_nav_;
      return f;
    }
    left_ = true;
    const Eigen::Vector2d d_ref = (f_ref.p_nb_n - anchor_ref_).head<2>();
    const Eigen::Vector2d d_nav = (p_nav_n - anchor_nav_).head<2>();
    if (d_ref.norm() < cfg_.baseline_m || d_nav.norm() < 1e-3) return std::nullopt;
    psi_ = std::atan2(d_ref.y(), d_ref.x()) - std::atan2(d_nav.y(), d_nav.x());
    psi_ = std::remainder(psi_, 2.0 * std::numbers::pi);
    R_ = Eigen::AngleAxisd(psi_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t_ = anchor_ref_ - R_ * anchor_nav_;
    aligned_ = true;
  }
  PositionFix f = f_ref;
  f.p_nb_n = to_nav(f_ref.p_nb_n);
  const double sh = std::max(f_ref.sigma_m.x(), f_ref.sigma_m.y());
  f.sigma_m = Eigen::Vector3d(sh, sh, f_ref.sigma_m.z());
  return f;
}

OutageReport reanchored_outage_errors(const OutageSchedule& s, std::span<const std::int64_t> t_ns,
                                      std::span<const Eigen::Vector3d> p_n, std::span<const PositionFix> reference,
                                      double heading_window_s, double max_ref_gap_s) {
  check_track(t_ns, p_n);
  OutageReport rep;
  if (t_ns.empty() || reference.empty()) return rep;
  const auto at = [](double t_s) { return static_cast<std::int64_t>(std::llround(t_s * kNsPerS)); };
  for (const Outage& o : outages(s, to_s(t_ns.back()))) {
    const auto it = std::lower_bound(t_ns.begin(), t_ns.end(), at(o.end_s));
    if (it == t_ns.begin() || it == t_ns.end()) continue;
    const std::int64_t t_end = *(it - 1);
    const std::int64_t t_start = at(o.start_s);
    const std::int64_t t_w = at(o.start_s - heading_window_s);
    const auto a0 = interpolate_track(t_ns, p_n, t_w);
    const auto a1 = interpolate_track(t_ns, p_n, t_start);
    const auto r0 = reference_at(reference, t_w, max_ref_gap_s);
    double sh = 0.0;
    const auto r1 = reference_at(reference, t_start, max_ref_gap_s);
    const auto r_end = reference_at(reference, t_end, max_ref_gap_s, &sh);
    if (!a0 || !a1 || !r0 || !r1 || !r_end || t_end < t_start) continue;
    const Eigen::Vector2d d_trk = (*a1 - *a0).head<2>();
    const Eigen::Vector2d d_ref = (*r1 - *r0).head<2>();
    if (d_trk.norm() < 0.5 || d_ref.norm() < 0.5) continue;
    const double dpsi = std::atan2(d_ref.y(), d_ref.x()) - std::atan2(d_trk.y(), d_trk.x());
    const Eigen::Rotation2Dd rot(dpsi);
    const Eigen::Vector2d p_end = r1->head<2>() + rot * (p_n[static_cast<std::size_t>(it - t_ns.begin()) - 1] - *a1).head<2>();
    OutageError e;
    e.outage = o;
    e.t_eval_s = to_s(t_end);
    e.horizontal_error_m = (p_end - r_end->head<2>()).norm();
    e.ref_sigma_h_m = sh;
    e.duration_s = o.end_s - o.start_s;
    rep.outages.push_back(e);
  }
  summarise(rep);
  return rep;
}

}  // namespace memsnav::nav::gnss
