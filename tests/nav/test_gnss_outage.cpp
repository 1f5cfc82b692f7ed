// GNSS outage schedule (the rtk-imu-walk publisher's: 25 s of GNSS, then 15 s out / 30 s in, none in
// the last 45 s) and the outage-end and track-vs-fix metrics on synthetic tracks with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "memsnav/nav/evaluation.hpp"
#include "memsnav/nav/gnss_outage.hpp"

using namespace memsnav::nav;

namespace {

std::int64_t ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

// A walk on a circle of radius 5 m at 1 m/s, sampled at 100 Hz, and fixes at 4 Hz of sigma 1 cm.
struct Walk {
  std::vector<std::int64_t> t_ns;
  std::vector<Eigen::Vector3d> p;
  std::vector<PositionFix> fixes;
};
Eigen::Vector3d circle(double t) { return {5.0 * std::cos(t / 5.0), 5.0 * std::sin(t / 5.0), 0.0}; }
Walk walk(double t0, double duration) {
  Walk w;
  for (int i = 0; i <= static_cast<int>(duration * 100.0); ++i) {
    const double t = t0 + i * 0.01;
    w.t_ns.push_back(ns(t));
    w.p.push_back(circle(t - t0));
  }
  for (int i = 0; i <= static_cast<int>(duration * 4.0); ++i) {
    PositionFix f;
    f.t_ns = ns(t0 + i * 0.25);
    f.p_nb_n = circle(i * 0.25);
    f.sigma_m = Eigen::Vector3d::Constant(0.01);
    w.fixes.push_back(f);
  }
  return w;
}

}  // namespace

TEST(GnssOutage, PublisherScheduleOnTheWalkLength) {
  const double t0 = 1000.0;
  const gnss::OutageSchedule s = gnss::publisher_schedule(t0, t0 + 134.0);
  EXPECT_TRUE(gnss::fix_in_use(s, t0));
  EXPECT_TRUE(gnss::fix_in_use(s, t0 + 24.99));
  EXPECT_FALSE(gnss::fix_in_use(s, t0 + 25.0));
  EXPECT_FALSE(gnss::fix_in_use(s, t0 + 39.99));
  EXPECT_TRUE(gnss::fix_in_use(s, t0 + 40.0));
  EXPECT_TRUE(gnss::fix_in_use(s, t0 + 69.99));
  EXPECT_FALSE(gnss::fix_in_use(s, t0 + 70.0));
  EXPECT_FALSE(gnss::fix_in_use(s, t0 + 84.9));
  EXPECT_TRUE(gnss::fix_in_use(s, t0 + 85.0));
  EXPECT_TRUE(gnss::fix_in_use(s, t0 + 115.0));  // would be the third outage, but it is in the last 45 s
  const auto o = gnss::outages(s, t0 + 134.0);
  ASSERT_EQ(o.size(), 2U);
  EXPECT_DOUBLE_EQ(o[0].start_s, t0 + 25.0);
  EXPECT_DOUBLE_EQ(o[0].end_s, t0 + 40.0);
  EXPECT_DOUBLE_EQ(o[1].start_s, t0 + 70.0);
  EXPECT_DOUBLE_EQ(o[1].end_s, t0 + 85.0);
}

TEST(GnssOutage, LastOutageIsCutAtLastAndNoOutagesWhenLengthIsZero) {
  gnss::OutageSchedule s;
  s.first_outage_s = 10.0;
  s.outage_s = 15.0;
  s.between_s = 5.0;
  s.last_s = 50.0;
  const auto o = gnss::outages(s, 1000.0);
  ASSERT_EQ(o.size(), 2U);  // [10, 25), [30, 45); the next would start at 50
  EXPECT_DOUBLE_EQ(o[1].end_s, 45.0);
  s.last_s = 40.0;
  const auto cut = gnss::outages(s, 1000.0);
  ASSERT_EQ(cut.size(), 2U);
  EXPECT_DOUBLE_EQ(cut[1].end_s, 40.0);
  s.outage_s = 0.0;
  EXPECT_TRUE(gnss::outages(s, 1000.0).empty());
  EXPECT_TRUE(gnss::fix_in_use(s, 12.0));
  s.outage_s = -1.0;
  EXPECT_THROW(gnss::validate(s), std::invalid_argument);
  s.outage_s = 5.0;
  s.between_s = 0.0;
  EXPECT_THROW(gnss::validate(s), std::invalid_argument);
}

TEST(GnssOutage, FixesInUseDropTheOutages) {
  const Walk w = walk(0.0, 134.0);
  const gnss::OutageSchedule s = gnss::publisher_schedule(0.0, 134.0);
  const auto used = gnss::fixes_in_use(s, w.fixes);
  EXPECT_EQ(w.fixes.size() - used.size(), 2U * 15U * 4U);  // 4 Hz, two 15-s outages
  for (const auto& f : used) EXPECT_TRUE(gnss::fix_in_use(s, static_cast<double>(f.t_ns) * 1e-9));
}

TEST(GnssOutage, ErrorAtTheEndOfEachOutage) {
  Walk w = walk(500.0, 134.0);
  const gnss::OutageSchedule s = gnss::publisher_schedule(500.0, 634.0);
  // The "navigated" track drifts away at 0.1 m/s east during the first outage and at 0.2 m/s north
  // during the second; fixes pull it back in between.
  for (std::size_t i = 0; i < w.t_ns.size(); ++i) {
    const double t = static_cast<double>(w.t_ns[i]) * 1e-9 - 500.0;
    if (t >= 25.0 && t < 40.0) w.p[i].y() += 0.1 * (t - 25.0);
    if (t >= 70.0 && t < 85.0) w.p[i].x() += 0.2 * (t - 70.0);
    w.p[i].z() += 3.0;  // vertical error does not count
  }
  // Evaluated at the last sample before the end (t = end - 0.01 s): drift 1.499 m and 2.998 m.
  const auto rep = gnss::outage_end_errors(s, w.t_ns, w.p, w.fixes, 0.3);
  ASSERT_EQ(rep.outages.size(), 2U);
  EXPECT_NEAR(rep.outages[0].t_eval_s, 539.99, 1e-6);
  EXPECT_NEAR(rep.outages[0].horizontal_error_m, 1.499, 2e-3);  // reference interpolated on a circle
  EXPECT_NEAR(rep.outages[1].horizontal_error_m, 2.998, 2e-3);
  EXPECT_NEAR(rep.outages[0].ref_sigma_h_m, std::sqrt(2.0) * 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(rep.outages[0].duration_s, 15.0);
  EXPECT_NEAR(rep.max_m, 2.998, 2e-3);
  EXPECT_NEAR(rep.mean_m, (1.499 + 2.998) / 2.0, 2e-3);
  EXPECT_NEAR(rep.rms_m, std::sqrt((1.499 * 1.499 + 2.998 * 2.998) / 2.0), 2e-3);
  // Reference fixes only every 2 s: none within 0.3 s on both sides of the evaluated time.
  std::vector<PositionFix> sparse;
  for (std::size_t i = 0; i < w.fixes.size(); i += 8) sparse.push_back(w.fixes[i]);
  EXPECT_TRUE(gnss::outage_end_errors(s, w.t_ns, w.p, sparse, 0.3).outages.empty());
  EXPECT_EQ(gnss::outage_end_errors(s, w.t_ns, w.p, sparse, 2.0).outages.size(), 2U);
}

TEST(GnssOutage, TrackVsFixesCountsSigmas) {
  Walk w = walk(0.0, 60.0);
  auto exact = gnss::track_vs_fixes(w.t_ns, w.p, w.fixes);
  EXPECT_EQ(exact.fixes, w.fixes.size());
  EXPECT_LT(exact.rms_horizontal_m, 1e-9);
  EXPECT_DOUBLE_EQ(exact.within_1sigma, 1.0);
  EXPECT_NEAR(exact.median_sigma_h_m, std::sqrt(2.0) * 0.01, 1e-12);
  // Offset by 1.5 sigma_h: outside 1 sigma, inside 2.
  for (auto& p : w.p) p.x() += 1.5 * std::sqrt(2.0) * 0.01;
  const auto off = gnss::track_vs_fixes(w.t_ns, w.p, w.fixes);
  EXPECT_DOUBLE_EQ(off.within_1sigma, 0.0);
  EXPECT_DOUBLE_EQ(off.within_2sigma, 1.0);
  EXPECT_NEAR(off.rms_horizontal_m, 1.5 * std::sqrt(2.0) * 0.01, 1e-9);
}

TEST(GnssOutage, InterpolateAndBadTracks) {
  const std::vector<std::int64_t> t{0, 10, 20};
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {1, 2, 3}, {3, 2, 1}};
  EXPECT_TRUE(interpolate_track(t, p, 15)->isApprox(Eigen::Vector3d(2, 2, 2)));
  EXPECT_TRUE(interpolate_track(t, p, 10)->isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(interpolate_track(t, p, 21));
  EXPECT_FALSE(interpolate_track(t, p, -1));
  // A repeated time: the last sample at it, and from there on to the next.
  const std::vector<std::int64_t> rep{0, 10, 10, 20};
  const std::vector<Eigen::Vector3d> rp{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {4, 4, 4}};
  EXPECT_TRUE(interpolate_track(rep, rp, 10)->isApprox(Eigen::Vector3d(2, 2, 2)));
  EXPECT_TRUE(interpolate_track(rep, rp, 15)->isApprox(Eigen::Vector3d(3, 3, 3)));
  EXPECT_THROW(interpolate_track(t, rp, 5), std::invalid_argument);
  const std::vector<std::int64_t> back{0, 10, 10};
  EXPECT_THROW(gnss::track_vs_fixes(back, p, {}), std::invalid_argument);
  const std::vector<Eigen::Vector3d> short_p{{0, 0, 0}};
  EXPECT_THROW(gnss::track_vs_fixes(t, short_p, {}), std::invalid_argument);
}

namespace {

// reference_at and interpolate_track as they were written before both called interpolate_between: the
// contract the regression below holds them to, bit for bit.
std::optional<Eigen::Vector3d> reference_at_as_written(std::span<const PositionFix> reference, std::int64_t at_ns,
                                                       double max_gap_s, double* sigma_h_m) {
  const auto sigma_h = [](const PositionFix& f) { return std::hypot(f.sigma_m.x(), f.sigma_m.y()); };
  const auto it = std::lower_bound(reference.begin(), reference.end(), at_ns,
                                   [](const PositionFix& f, std::int64_t t) { return f.t_ns < t; });
  if (it == reference.end()) return std::nullopt;
  const auto max_gap_ns = static_cast<double>(max_gap_s) * 1e9;
  if (it->t_ns == at_ns) {
    if (sigma_h_m != nullptr) *sigma_h_m = sigma_h(*it);
    return it->p_nb_n;
  }
  if (it == reference.begin()) return std::nullopt;
  const PositionFix& a = *(it - 1);
  const PositionFix& b = *it;
  if (static_cast<double>(at_ns - a.t_ns) > max_gap_ns || static_cast<double>(b.t_ns - at_ns) > max_gap_ns)
    return std::nullopt;
  const double w = static_cast<double>(at_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  if (sigma_h_m != nullptr) *sigma_h_m = std::max(sigma_h(a), sigma_h(b));
  return ((1.0 - w) * a.p_nb_n + w * b.p_nb_n).eval();
}

std::optional<Eigen::Vector3d> interpolate_track_as_written(std::span<const std::int64_t> t_ns,
                                                            std::span<const Eigen::Vector3d> p_nb_n,
                                                            std::int64_t at_ns) {
  if (t_ns.empty() || at_ns < t_ns.front() || at_ns > t_ns.back()) return std::nullopt;
  const auto j = static_cast<std::size_t>(std::upper_bound(t_ns.begin(), t_ns.end(), at_ns) - t_ns.begin()) - 1;
  if (t_ns[j] == at_ns) return p_nb_n[j];
  const double w = static_cast<double>(at_ns - t_ns[j]) / static_cast<double>(t_ns[j + 1] - t_ns[j]);
  return ((1.0 - w) * p_nb_n[j] + w * p_nb_n[j + 1]).eval();
}

bool same_bits(const std::optional<Eigen::Vector3d>& a, const std::optional<Eigen::Vector3d>& b) {
  return a.has_value() == b.has_value() && (!a || std::memcmp(a->data(), b->data(), 3 * sizeof(double)) == 0);
}

}  // namespace

// 100 000 queries on random fix sets (repeated times, gaps beyond the limit, queries before the first fix,
// after the last and exactly on fixes): reference_at and interpolate_track answer bit for bit as written.
TEST(GnssOutage, ReferenceAtAndInterpolateTrackKeepTheirAnswersBitForBit) {
  std::mt19937_64 rng(20261218);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto pick = [&](std::int64_t lo, std::int64_t hi) { return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng); };
  const double gaps_s[] = {0.0, 0.05, 0.3, 1.0, 5.0};
  std::size_t mismatches = 0, hits = 0, before = 0, after = 0, refused = 0, interpolated = 0;
  std::string first_mismatch;
  for (int set = 0; set < 1000; ++set) {
    std::vector<PositionFix> fixes(static_cast<std::size_t>(pick(0, 40)));
    std::int64_t t = pick(-1'000'000'000'000, 1'000'000'000'000);
    for (auto& f : fixes) {
      const auto r = pick(0, 9);  // repeated time, a short step, a long one (beyond most gap limits)
      t += r == 0 ? 0 : r < 7 ? pick(1, 250'000'000) : pick(250'000'001, 20'000'000'000);
      f.t_ns = t;
      f.p_nb_n = {uniform(-1e4, 1e4), uniform(-1e4, 1e4), uniform(-50, 50)};
      f.sigma_m = {uniform(0.005, 3.0), uniform(0.005, 3.0), uniform(0.01, 5.0)};
    }
    std::vector<std::int64_t> t_ns;
    std::vector<Eigen::Vector3d> p;
    for (const auto& f : fixes) {
      t_ns.push_back(f.t_ns);
      p.push_back(f.p_nb_n);
    }
    for (int q = 0; q < 100; ++q) {
      std::int64_t at = 0;
      const auto kind = pick(0, 9);
      if (fixes.empty()) at = pick(-1'000'000'000, 1'000'000'000);
      else if (kind < 2) at = fixes[static_cast<std::size_t>(pick(0, static_cast<std::int64_t>(fixes.size()) - 1))].t_ns;
      else if (kind == 2) at = fixes.front().t_ns - pick(1, 2'000'000'000);
      else if (kind == 3) at = fixes.back().t_ns + pick(1, 2'000'000'000);
      else if (kind < 7) at = pick(fixes.front().t_ns, fixes.back().t_ns);
      else {  // between two neighbouring fixes (most of a span's time is in its long steps)
        const auto j = static_cast<std::size_t>(pick(0, static_cast<std::int64_t>(fixes.size()) - 1));
        at = pick(fixes[j].t_ns, fixes[std::min(j + 1, fixes.size() - 1)].t_ns);
      }
      const double gap_s = gaps_s[pick(0, 4)];
      double sigma_old = -1.0, sigma_new = -1.0;
      const auto old_ref = reference_at_as_written(fixes, at, gap_s, &sigma_old);
      const auto new_ref = gnss::reference_at(fixes, at, gap_s, &sigma_new);
      const auto old_track = interpolate_track_as_written(t_ns, p, at);
      const auto new_track = interpolate_track(t_ns, p, at);
      const bool exact = std::binary_search(t_ns.begin(), t_ns.end(), at);
      hits += exact;
      before += !fixes.empty() && at < fixes.front().t_ns;
      after += !fixes.empty() && at > fixes.back().t_ns;
      refused += !exact && old_track && !old_ref;
      interpolated += !exact && old_ref.has_value();
      const bool same = same_bits(old_ref, new_ref) && std::memcmp(&sigma_old, &sigma_new, sizeof(double)) == 0 &&
                        same_bits(old_track, new_track);
      if (!same && mismatches++ == 0)
        first_mismatch = "set " + std::to_string(set) + " query " + std::to_string(q) + " at " + std::to_string(at);
    }
  }
  EXPECT_EQ(mismatches, 0u) << first_mismatch;
  // Every rule was exercised, often.
  EXPECT_GT(hits, 10'000u);
  EXPECT_GT(before, 5'000u);
  EXPECT_GT(after, 5'000u);
  EXPECT_GT(refused, 5'000u);
  EXPECT_GT(interpolated, 10'000u);
}

TEST(GnssOutage, InterpolateBetweenTwoPoints) {
  const Eigen::Vector3d a(1, 2, 3), b(5, -2, 3);
  EXPECT_EQ(interpolate_between(10, a, 20, b, 10), a);
  EXPECT_EQ(interpolate_between(10, a, 20, b, 20), b);
  EXPECT_TRUE(interpolate_between(10, a, 20, b, 15).isApprox(Eigen::Vector3d(3, 0, 3)));
  EXPECT_TRUE(interpolate_between(10, a, 20, b, 30).isApprox(Eigen::Vector3d(9, -6, 3)));  // beyond: the same line
  // reference_at's own rules around it: the first of repeated times on an exact hit, nothing across a gap.
  std::vector<PositionFix> fixes(3);
  fixes[0].t_ns = 0;
  fixes[1].t_ns = fixes[2].t_ns = 1'000'000'000;
  fixes[1].p_nb_n = a;
  fixes[2].p_nb_n = b;
  EXPECT_EQ(*gnss::reference_at(fixes, 1'000'000'000, 0.3), a);
  EXPECT_FALSE(gnss::reference_at(fixes, 500'000'000, 0.3));
  EXPECT_TRUE(gnss::reference_at(fixes, 500'000'000, 0.5)->isApprox(0.5 * a));
}

TEST(GnssFrameAligner, HeadingOfTheNavigationFrameFromTheFirstMetresOfWalking) {
  // The fixes are in NED; the navigator's n has x along the unit's initial forward, 2 rad clockwise from
  // north, and starts at its own origin 0.05 m from the first fix (lever arm).
  const double psi0 = 2.0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(psi0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t0(0.05, 0.0, 0.0);
  const auto ref_at = [](double t) -> Eigen::Vector3d {
    if (t < 10.0) return Eigen::Vector3d(0.002 * std::sin(t), 0.0, 0.0);  // standing, GNSS jitter
    const double s = 1.2 * (t - 10.0);                                  // then a curved walk
    return {5.0 * std::sin(s / 5.0), 5.0 * (1.0 - std::cos(s / 5.0)), 0.0};
  };
  gnss::FrameAligner al;
  // A navigator that takes each forwarded fix as its position and dead-reckons perfectly in between.
  Eigen::Vector3d nav_at_last = Eigen::Vector3d::Zero(), ref_at_last = ref_at(0.0);
  std::size_t forwarded = 0, withheld = 0;
  double aligned_at = 0.0;
  for (int k = 0; k <= 4 * 30; ++k) {
    const double t = 0.25 * k;
    PositionFix f;
    f.t_ns = ns(t);
    f.p_nb_n = ref_at(t) + t0;
    f.sigma_m = {0.01, 0.02, 0.03};
    const Eigen::Vector3d p_nav = nav_at_last + R.transpose() * (ref_at(t) - ref_at_last);
    const auto out = al.push(f, p_nav);
    if (!out) {
      ++withheld;
      continue;
    }
    ++forwarded;
    nav_at_last = out->p_nb_n;
    ref_at_last = ref_at(t);
    if (al.aligned() && aligned_at == 0.0) aligned_at = t;
    // Before alignment a fix turned by the wrong heading moves the navigator by at most ~2 x the radius.
    EXPECT_LT((out->p_nb_n - p_nav).head<2>().norm(), al.aligned() ? 0.01 : 0.6) << t;
    if (al.aligned()) {
      EXPECT_DOUBLE_EQ(out->sigma_m.x(), 0.02);
    }
  }
  ASSERT_TRUE(al.aligned());
  EXPECT_NEAR(al.heading_rad(), psi0, 1e-3);
  EXPECT_GT(withheld, 5U);            // coasting over the baseline while the heading is unknown
  EXPECT_LT(aligned_at, 10.0 + 5.0);  // 4 m of walking at 1.2 m/s
  EXPECT_GT(forwarded, 40U + 60U);
  const Eigen::Vector3d p_nav = nav_at_last + R.transpose() * (ref_at(30.0) - ref_at_last);
  EXPECT_LT((al.to_reference(p_nav) - (ref_at(30.0) + t0)).norm(), 0.01);
}

TEST(GnssOutage, ReanchoredOutageErrorsForATrackThatTakesNoFixes) {
  // Straight walk at 1 m/s, 30 deg from north; the dead-reckoning track is in its own frame (turned by
  // 0.7 rad, offset) and 5 % long: the error after 15 s of coasting is 5 % of 15 m.
  const Walk w0 = walk(0.0, 134.0);
  const Eigen::Vector3d dir(std::cos(0.5236), std::sin(0.5236), 0.0);
  std::vector<PositionFix> ref;
  for (const auto& f : w0.fixes) {
    PositionFix g = f;
    g.p_nb_n = dir * (static_cast<double>(f.t_ns) * 1e-9);
    ref.push_back(g);
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3d> p;
  for (auto t : w0.t_ns) p.push_back(1.05 * (R * dir * (static_cast<double>(t) * 1e-9)) + Eigen::Vector3d(3, -4, 1));
  const gnss::OutageSchedule s = gnss::publisher_schedule(0.0, 134.0);
  const auto rep = gnss::reanchored_outage_errors(s, w0.t_ns, p, ref, 3.0);
  ASSERT_EQ(rep.outages.size(), 2U);
  EXPECT_NEAR(rep.outages[0].horizontal_error_m, 0.05 * 14.99, 1e-6);
  EXPECT_NEAR(rep.outages[1].horizontal_error_m, 0.05 * 14.99, 1e-6);
  // Standing still before the outage: no course, left out.
  std::vector<Eigen::Vector3d> still(p.size(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(gnss::reanchored_outage_errors(s, w0.t_ns, still, ref, 3.0).outages.empty());
}
