// The hand-held walk of ../shared/data/rtk-imu-walk (TDK ICM45686 at ~152 Hz, u-blox X20 RTK fixes at
// 4 Hz, 134 s of walking in tight turns): with GNSS removed for 15 s at a time on the publisher's
// schedule, the horizontal error at the end of each outage for the zupt-free INS ("ins", fused with
// the fixes in use) and for step-and-heading ("pdr", re-anchored at each outage start), against the
// RTK-fixed track; the full-GNSS fused track against the fixes' standard deviations (at the antenna,
// which the fixes measure); and, with every other fix withheld, the forward and the smoothed track
// (NavConfig::smoother "rts") against the fixes withheld.
// Figures and the command that prints them: docs/nav_aiding.md. The thresholds are what this code
// achieves, with a margin; they fail when the fusion or a navigator gets worse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "memsnav/io/rtklib_pos.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/gnss_outage.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"

using namespace memsnav;

namespace {

const std::filesystem::path kDir = std::filesystem::path(MEMSNAV_SHARED_DATA_DIR) / "rtk-imu-walk";

// Antenna relative to the IMU in body FRD: the publisher's imu_offset (0, 0.05, 0) m in its body axes
// (imu_misalign rpy 180, 0, -90: its x = FRD y, its y = -FRD x), so the antenna is 5 cm along FRD x.
const Eigen::Vector3d kLeverArm_b(0.05, 0.0, 0.0);


struct Fixes {
  std::vector<nav::PositionFix> all;  ///< fix and float (Q <= 2), NED about the first epoch
  std::vector<nav::PositionFix> rtk;  ///< RTK-fixed only (Q = 1): the reference track
};

Fixes load_fixes(bool with_velocity) {
  const io::RtkPosFile pos = io::read_rtklib_pos(kDir / "gnss_1730_sf.pos");
  io::PositionFixOptions o;
  o.max_q = 2;
  o.lever_arm_b = kLeverArm_b;
  // Doppler velocity sigmas of the same epochs (position_fixes keeps the epochs with Q <= max_q in order).
  std::vector<Eigen::Vector3d> sd_v;
  for (const auto& e : pos.epochs)
    if (e.q <= o.max_q && e.sd_v_neu_mps) sd_v.push_back(*e.sd_v_neu_mps);
  Fixes f;
  const auto fixes = io::position_fixes(pos, o);
  EXPECT_EQ(sd_v.size(), fixes.size());
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    nav::PositionFix fix = fixes[i].fix;
    if (with_velocity && fixes[i].v_n_mps && i < sd_v.size()) {
      fix.v_nb_n = fixes[i].v_n_mps;
      fix.v_sigma_mps = sd_v[i].cwiseMax(1e-3);
    }
    f.all.push_back(fix);
    if (fixes[i].q == 1) f.rtk.push_back(fix);
  }
  return f;
}

struct Track {
  std::vector<std::int64_t> t_ns;
  std::vector<Eigen::Vector3d> p;  ///< m, n (the fixes' NED when fused: the filter finds its heading in it)
  /// The antenna (p + R_nb kLeverArm_b; p for a navigator without 3-D attitude): what the fixes measure.
  std::vector<Eigen::Vector3d> p_antenna;
  std::size_t fixes_given = 0;
  /// After each fix was applied: |p - fix| horizontal over the fix's sigma_h (a posteriori residuals).
  std::vector<double> post_over_sigma, post_m;
  /// Each sample's state after its fixes, or the smoothed states (RunOptions::smooth).
  std::vector<nav::NavState> states;
};

struct RunOptions {
  bool every_other_fix = false;  // give only the fixes of even index (the others are withheld)
  bool smooth = false;           // NavConfig::smoother "rts"; Track::states are the smoothed ones
};

// Runs `method` over the _sf log; fixes in use (by the schedule) are given to the navigator at the
// first sample at or after their time. p, p_antenna: each sample's state before its fixes (a priori).
Track run(const std::string& method, const std::vector<nav::PositionFix>* fixes, const nav::gnss::OutageSchedule& s,
          RunOptions opt = {}) {
  auto src = io::open_source("rtkimu:" + (kDir / "imu_1730_sf.csv").string());
  nav::NavConfig cfg;
  if (opt.smooth) cfg.smoother = "rts";
  const nav::ImuConverter conv(src->layout(), cfg.front_end, "imu_1730_sf.csv");
  auto navr = nav::make_navigator(method, cfg);
  Track tr;
  if (!navr) {
    ADD_FAILURE() << "no navigator " << method;
    return tr;
  }
  Frame fr;
  std::size_t k = 0;
  bool first = true;
  nav::ImuSample smp;
  while (src->next(fr)) {
    conv.convert(fr, smp);
    if (first) {
      nav::NavInit init;
      init.t_ns = smp.t_ns - 1;
      navr->reset(init);
      first = false;
    }
    navr->push(smp);
    tr.t_ns.push_back(smp.t_ns);
    const nav::NavState before = navr->state_without_covariance();
    tr.p.push_back(before.p_nb_n);
    tr.p_antenna.push_back(before.q_nb ? Eigen::Vector3d(before.p_nb_n + *before.q_nb * kLeverArm_b) : before.p_nb_n);
    if (fixes != nullptr) {
      for (; k < fixes->size() && (*fixes)[k].t_ns <= smp.t_ns; ++k) {
        const auto& f = (*fixes)[k];
        if (!nav::gnss::fix_in_use(s, static_cast<double>(f.t_ns) * 1e-9) || (opt.every_other_fix && k % 2 == 1))
          continue;
        EXPECT_TRUE(navr->fix(f)) << method << " takes no fixes";
        ++tr.fixes_given;
        // The antenna after the update (the IMU plus the lever arm) against the fix.
        const nav::NavState st = navr->state();
        const Eigen::Vector3d ant = st.p_nb_n + (st.q_nb ? *st.q_nb * f.lever_arm_b : Eigen::Vector3d::Zero());
        const double e = (ant - f.p_nb_n).head<2>().norm();
        tr.post_m.push_back(e);
        tr.post_over_sigma.push_back(e / std::hypot(f.sigma_m.x(), f.sigma_m.y()));
      }
    }
    tr.states.push_back(navr->state_without_covariance());
  }
  if (opt.smooth) tr.states = navr->smoothed_track();
  return tr;
}

double seconds(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

}  // namespace

double fraction_within(const std::vector<double>& v, double k) {
  std::size_t n = 0;
  for (double x : v) n += x <= k ? 1U : 0U;
  return v.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(v.size());
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

TEST(RtkWalk, OutageEndErrorsOfInsAndPdrAndTheFusedTrack) {
  ASSERT_TRUE(std::filesystem::exists(kDir / "imu_1730_sf.csv")) << kDir;
  const Fixes fx = load_fixes(true);
  const Fixes fx_pos = load_fixes(false);
  ASSERT_GT(fx.rtk.size(), 300U);
  const auto sched = nav::gnss::publisher_schedule(seconds(fx.all.front().t_ns), seconds(fx.all.back().t_ns), 15.0);
  nav::gnss::OutageSchedule none = sched;
  none.outage_s = 0.0;

  const Track ins = run("ins", &fx.all, sched);
  // The fixes are of the antenna, 5 cm from the IMU: the tracks are compared at the antenna.
  const auto ins_rep = nav::gnss::outage_end_errors(sched, ins.t_ns, ins.p_antenna, fx.rtk);
  const Track ins_pos = run("ins", &fx_pos.all, sched);
  const auto ins_pos_rep = nav::gnss::outage_end_errors(sched, ins_pos.t_ns, ins_pos.p_antenna, fx.rtk);
  const Track pdr = run("pdr", nullptr, sched);
  const auto pdr_rep = nav::gnss::reanchored_outage_errors(sched, pdr.t_ns, pdr.p, fx.rtk);
  const Track full = run("ins", &fx.all, none);
  const auto vs = nav::gnss::track_vs_fixes(full.t_ns, full.p_antenna, fx.all);

  std::printf("outage (s after first fix)  ins pos+vel  ins pos  pdr (m)\n");
  for (std::size_t i = 0; i < ins_rep.outages.size(); ++i)
    std::printf("%5.1f-%5.1f               %6.2f   %6.2f   %6.2f\n", ins_rep.outages[i].outage.start_s - sched.origin_s,
                ins_rep.outages[i].outage.end_s - sched.origin_s, ins_rep.outages[i].horizontal_error_m,
                i < ins_pos_rep.outages.size() ? ins_pos_rep.outages[i].horizontal_error_m : -1.0,
                i < pdr_rep.outages.size() ? pdr_rep.outages[i].horizontal_error_m : -1.0);
  std::printf("full GNSS, a priori (antenna before each fix): %zu fixes, rms %.3f m, max %.3f m, median sigma_h %.3f m, "
              "within 1/2/3 sigma_h %.2f/%.2f/%.2f\n", vs.fixes, vs.rms_horizontal_m, vs.max_horizontal_m,
              vs.median_sigma_h_m, vs.within_1sigma, vs.within_2sigma, vs.within_3sigma);
  std::printf("full GNSS, a posteriori (antenna after each fix): %zu fixes, rms %.3f m, within 1/2/3 sigma_h "
              "%.2f/%.2f/%.2f\n", full.post_m.size(), rms(full.post_m), fraction_within(full.post_over_sigma, 1.0),
              fraction_within(full.post_over_sigma, 2.0), fraction_within(full.post_over_sigma, 3.0));

  // Measured (docs/nav_aiding.md): ins 6.69 / 2.24 m, pdr 10.77 / 9.09 m at the two outage ends; fused
  // track a priori rms 0.031 m (38 / 66 / 82 % within 1 / 2 / 3 sigma_h), a posteriori 0.016 m with
  // 66 / 91 / 98 %. Bounds: those with about 30 % margin.
  ASSERT_EQ(ins_rep.outages.size(), 2U);
  ASSERT_EQ(pdr_rep.outages.size(), 2U);
  for (const auto& o : ins_rep.outages) EXPECT_LT(o.horizontal_error_m, 9.0);
  for (const auto& o : pdr_rep.outages) EXPECT_LT(o.horizontal_error_m, 13.5);
  EXPECT_LT(ins_rep.mean_m, 6.0);
  EXPECT_LT(pdr_rep.mean_m, 12.5);
  EXPECT_GT(vs.fixes, 500U);
  EXPECT_LT(vs.rms_horizontal_m, 0.042);
  EXPECT_LT(rms(full.post_m), 0.022);
  EXPECT_GT(fraction_within(full.post_over_sigma, 2.0), 0.8);
  // The forward track between fixes is not within the fixes' sigmas (RTK-fixed sigma_h ~ 1.4 cm); the
  // smoothed one nearly is (next test).
}

namespace {

// The antenna (IMU + R_nb lever arm) at time t_ns, linear between the two samples around it.
std::optional<Eigen::Vector3d> antenna_at(const std::vector<nav::NavState>& s, std::int64_t t_ns,
                                          const Eigen::Vector3d& lever_b) {
  const auto it = std::lower_bound(s.begin(), s.end(), t_ns,
                                   [](const nav::NavState& a, std::int64_t t) { return a.t_ns < t; });
  if (it == s.begin() || it == s.end()) return std::nullopt;
  const nav::NavState& b = *it;
  const nav::NavState& a = *(it - 1);
  const auto ant = [&](const nav::NavState& x) { return Eigen::Vector3d(x.p_nb_n + *x.q_nb * lever_b); };
  const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return (1.0 - w) * ant(a) + w * ant(b);
}

struct HeldOut {
  std::vector<double> err_m, over_sigma;
};

// "ins" over the _sf log fused with every other fix; the track (forward, or smoothed with
// NavConfig::smoother "rts") against the fixes withheld, at the antenna.
HeldOut held_out_fixes(const std::vector<nav::PositionFix>& fixes, bool smooth) {
  nav::gnss::OutageSchedule none;
  none.outage_s = 0.0;
  const Track tr = run("ins", &fixes, none, {true, smooth});
  HeldOut h;
  for (std::size_t i = 1; i < fixes.size(); i += 2) {
    const auto a = antenna_at(tr.states, fixes[i].t_ns, fixes[i].lever_arm_b);
    if (!a) continue;
    const double e = (*a - fixes[i].p_nb_n).head<2>().norm();
    h.err_m.push_back(e);
    h.over_sigma.push_back(e / std::hypot(fixes[i].sigma_m.x(), fixes[i].sigma_m.y()));
  }
  return h;
}

}  // namespace

TEST(RtkWalk, SmoothedTrackBetweenFixesWithinTheirSigmas) {
  const Fixes fx = load_fixes(true);
  const HeldOut f = held_out_fixes(fx.all, false), s = held_out_fixes(fx.all, true);
  std::printf("every other fix withheld: forward rms %.3f m, within 1/2/3 sigma_h %.2f/%.2f/%.2f; smoothed rms %.3f m, "
              "within %.2f/%.2f/%.2f (%zu fixes)\n", rms(f.err_m), fraction_within(f.over_sigma, 1.0),
              fraction_within(f.over_sigma, 2.0), fraction_within(f.over_sigma, 3.0), rms(s.err_m),
              fraction_within(s.over_sigma, 1.0), fraction_within(s.over_sigma, 2.0), fraction_within(s.over_sigma, 3.0),
              s.err_m.size());
  // Measured: forward 0.028 m rms (38 / 68 / 88 %), smoothed 0.017 m (52 / 89 / 99 %; a consistent 2-D
  // error with the fix's own noise alone would give 63 / 98 / 99.99 %). Bounds with a margin.
  ASSERT_GT(s.err_m.size(), 250U);
  EXPECT_LT(rms(s.err_m), 0.75 * rms(f.err_m));
  EXPECT_LT(rms(s.err_m), 0.022);
  EXPECT_GT(fraction_within(s.over_sigma, 2.0), 0.8);
  EXPECT_GT(fraction_within(s.over_sigma, 3.0), 0.95);
}
