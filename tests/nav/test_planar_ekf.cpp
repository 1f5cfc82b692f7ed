// The planar error-state Kalman filter: propagation and the Joseph update against hand values, the
// still-period machinery (events, recalibrate, own detection, despiking), covariance health over long
// runs, and NEES consistency on seeded runs of the digital twin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "memsnav/experiment/methods.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/planar_ekf.hpp"
#include "memsnav/sim/rng.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "memsnav/sim/trajectory.hpp"
#include "nav_test_util.hpp"

using namespace memsnav;
namespace pl = memsnav::nav::planar;

namespace {
using memsnav::test::planar_sample;

// Wilson-Hilferty quantile of chi-square with nu degrees of freedom at standard-normal z.
double chi2_quantile(double nu, double z) {
  const double a = 2.0 / (9.0 * nu);
  return nu * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

nav::NavConfig quiet_config() {
  nav::NavConfig c;
  c.rate_hz = 100.0;
  c.detector.kind = "shoe";
  c.detector.window = 3;
  c.detector.sigma_a_mps2 = 0.02;
  c.detector.sigma_w_radps = 0.001;
  c.detector.threshold = 2.0;
  return c;
}

}  // namespace

TEST(PlanarEkf, PropagationMatchesConstantAccelerationAndTurn) {
  pl::State x = pl::initial_state(nav::NavInit{}, pl::InitialSigma{});
  const nav::ImuNoise noise;
  // 0.5 m/s^2 forward for 2 s: x = a t^2 / 2 = 1 m exactly (trapezoid on a linear velocity).
  for (int k = 0; k < 200; ++k) pl::propagate(x, Eigen::Vector2d(0.5, 0.0), 0.0, 0.01, noise, false);
  EXPECT_NEAR(x.p_nb_n.x(), 1.0, 1e-12);
  EXPECT_NEAR(x.v_nb_n.x(), 1.0, 1e-12);
  EXPECT_NEAR(x.p_nb_n.y(), 0.0, 1e-12);
  // Turn clockwise at 0.5 rad/s for pi s: heading pi/2, the body x axis now along n-y.
  pl::State t = pl::initial_state(nav::NavInit{}, pl::InitialSigma{});
  for (int k = 0; k < 1000; ++k) pl::propagate(t, Eigen::Vector2d::Zero(), 0.5, std::acos(-1.0) / 1000.0, noise, false);
  EXPECT_NEAR(t.psi_nb, std::acos(-1.0) / 2.0, 1e-12);
  pl::propagate(t, Eigen::Vector2d(1.0, 0.0), 0.0, 1.0, noise, false);
  EXPECT_NEAR(t.v_nb_n.y(), 1.0, 1e-12);
  EXPECT_NEAR(t.v_nb_n.x(), 0.0, 1e-12);
  // hold_heading: the rate is not integrated and the heading variance does not grow.
  const double p_psi = t.P(pl::kHead, pl::kHead);
  pl::propagate(t, Eigen::Vector2d::Zero(), 0.3, 1.0, noise, true);
  EXPECT_NEAR(t.psi_nb, std::acos(-1.0) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.P(pl::kHead, pl::kHead), p_psi);
  EXPECT_THROW(pl::propagate(t, Eigen::Vector2d::Zero(), 0.0, 0.0, noise, false), std::invalid_argument);
}

TEST(PlanarEkf, BiasErrorCovarianceGrowsAsTheory) {
  // Only an accelerometer bias uncertainty sigma_b: after T the position variance is (sigma_b T^2 / 2)^2.
  pl::InitialSigma s0;
  s0.p_m = s0.v_mps = s0.psi_rad = s0.b_g_radps = 1e-12;
  s0.b_a_mps2 = 0.01;
  pl::State x = pl::initial_state(nav::NavInit{}, s0);
  nav::ImuNoise quiet{1e-12, 1e-12, 1e-12, 1e-12};
  for (int k = 0; k < 1000; ++k) pl::propagate(x, Eigen::Vector2d::Zero(), 0.0, 0.01, quiet, false);
  EXPECT_NEAR(std::sqrt(x.P(pl::kPos, pl::kPos)), 0.01 * 100.0 / 2.0, 1e-3 * 0.5);
  EXPECT_NEAR(std::sqrt(x.P(pl::kVel, pl::kVel)), 0.01 * 10.0, 1e-4);
  // Their correlation is what lets a stop correct the position: dp and dv are almost collinear.
  const double rho = x.P(pl::kPos, pl::kVel) / std::sqrt(x.P(pl::kPos, pl::kPos) * x.P(pl::kVel, pl::kVel));
  EXPECT_GT(rho, 0.99);
}

TEST(PlanarEkf, JosephUpdateMatchesTheScalarKalmanGain) {
  pl::State x = pl::initial_state(nav::NavInit{}, pl::InitialSigma{});
  x.v_nb_n = Eigen::Vector2d(0.3, -0.1);
  x.P(pl::kVel, pl::kVel) = 0.04;
  const double sigma = 0.1;
  const pl::Update u = pl::zupt(x, sigma);
  const double expected_nis = 0.09 / (0.04 + 0.01) + 0.01 / (x.P(pl::kVel + 1, pl::kVel + 1) + 0.01);
  EXPECT_NEAR(pl::nis(x, u), expected_nis, 1e-12);
  const double nis = pl::apply_update(x, u);
  EXPECT_NEAR(nis, expected_nis, 1e-12);
  // Scalar gain K = P / (P + R): v = 0.3 - K 0.3, P = P R / (P + R).
  EXPECT_NEAR(x.v_nb_n.x(), 0.3 * 0.01 / 0.05, 1e-12);
  EXPECT_NEAR(x.P(pl::kVel, pl::kVel), 0.04 * 0.01 / 0.05, 1e-15);
  EXPECT_TRUE(pl::symmetric_positive_definite(x.P));
  pl::Update bad = u;
  bad.m = 0;
  EXPECT_THROW(pl::apply_update(x, bad), std::invalid_argument);
  pl::Update neg = pl::zaru(x, 0.0, 0.0);
  neg.H.setZero();
  EXPECT_THROW(pl::apply_update(x, neg), std::invalid_argument);  // S = 0 is not positive definite
}

TEST(PlanarEkf, ZaruEstimatesTheGyroBiasAtAStop) {
  nav::PlanarEkfNavigator n(quiet_config());
  n.reset(nav::NavInit{});
  EXPECT_TRUE(n.recalibrate());  // the navigator re-estimates its biases itself
  const double bias = 0.004;     // rad/s left by the calibration
  int k = 0;
  // Until the detector has seen enough to call the stop, the bias turns the heading.
  for (; k < 1000 && !n.state().still; ++k) n.push(planar_sample(k * 10'000'000LL, 0.0, 0.0, bias));
  ASSERT_TRUE(n.state().still) << "no stop detected in 10 s of rest";
  const double psi_at_stop = n.state().psi_nb;
  const int end = k + 300;
  for (; k < end; ++k) n.push(planar_sample(k * 10'000'000LL, 0.0, 0.0, bias));
  EXPECT_NEAR(n.filter().b_g, bias, 2e-4);
  EXPECT_TRUE(n.state().still);
  // Heading hold: once still, the bias does not turn the unit (3 s at 0.004 rad/s would be 0.012 rad).
  EXPECT_NEAR(n.state().psi_nb, psi_at_stop, 1e-6);
  EXPECT_GE(n.still_periods(), 1U);
}

TEST(PlanarEkf, StillEventsZeroTheVelocityAndSpikesAreRemoved) {
  pl::InitialSigma s0;
  s0.b_a_mps2 = 0.005;  // a fresh calibration
  nav::PlanarEkfNavigator n(quiet_config(), s0);
  n.reset(nav::NavInit{});
  std::int64_t t = 0;
  const std::int64_t dt = 10'000'000;
  // 1 s at 0.2 m/s^2 from rest: the detector's 2-axis statistic would call a constant force still, the
  // filter does not; then 1 s at -0.2 m/s^2 back to rest.
  for (int k = 0; k < 100; ++k, t += dt) n.push(planar_sample(t, 0.2, 0.0, 0.0));
  EXPECT_FALSE(n.state().still);
  EXPECT_NEAR(n.state().v_nb_n.x(), 0.2, 0.01);
  for (int k = 0; k < 100; ++k, t += dt) n.push(planar_sample(t, -0.2, 0.0, 0.0));
  EXPECT_NEAR(n.state().p_nb_n.x(), 0.2, 0.01);
  // The operator signals the stop: the zero-velocity updates hold the unit.
  n.still_start(t);
  for (int k = 0; k < 50; ++k, t += dt) n.push(planar_sample(t, 0.0, 0.0, 0.0));
  EXPECT_TRUE(n.state().still);
  EXPECT_NEAR(n.state().v_nb_n.norm(), 0.0, 1e-3);
  const Eigen::Vector3d p_stop = n.state().p_nb_n;
  // One 0.4 m/s^2 spike inside the stop does not move the unit (median of three).
  n.push(planar_sample(t, 0.4, -0.4, 0.03));
  t += dt;
  for (int k = 0; k < 20; ++k, t += dt) n.push(planar_sample(t, 0.0, 0.0, 0.0));
  EXPECT_NEAR((n.state().p_nb_n - p_stop).norm(), 0.0, 1e-4);
  n.still_end(t);
  for (int k = 0; k < 5; ++k, t += dt) n.push(planar_sample(t, 0.5, 0.0, 0.0));
  EXPECT_FALSE(n.state().still);
  EXPECT_THROW(n.push(planar_sample(t - dt, 0.0, 0.0, 0.0)), std::invalid_argument);
}

TEST(PlanarEkf, CovarianceStaysSymmetricPositiveDefiniteOverLongRuns) {
  // One hour at 100 Hz: 40 min of moves, turns and stops, then 20 min without a single stop: P must
  // stay symmetric positive definite (checked every 97 samples and at the end).
  nav::PlanarEkfNavigator n(quiet_config());
  n.reset(nav::NavInit{});
  sim::Engine eng = sim::make_engine(5, 0);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::int64_t t = 0;
  const std::int64_t dt = 10'000'000;
  bool ok = true;
  double max_var = 0.0;
  for (int k = 0; k < 360'000 && ok; ++k, t += dt) {
    const double ts = static_cast<double>(k) * 0.01;
    // Each 30 s: 10 s of one full sine of acceleration (back to rest), 10 s of one full sine of turn
    // rate, 10 s still; the last 20 min move and turn at once without stopping.
    const double ph = std::fmod(ts, 30.0), sn = std::sin(2.0 * std::acos(-1.0) * ts / 10.0);
    const bool tail = k >= 240'000;
    const double fx = (tail || ph < 10.0) ? 0.3 * sn : 0.0;
    const double wz = (tail || (ph >= 10.0 && ph < 20.0)) ? 0.2 * sn : 0.0;
    n.push(planar_sample(t, fx + 0.01 * nd(eng), 0.01 * nd(eng), wz + 0.001 * nd(eng)));
    if (k % 97 == 0 || k > 360'000 - 3) {
      ok = pl::symmetric_positive_definite(n.filter().P);
      max_var = std::max(max_var, n.filter().P.diagonal().maxCoeff());
    }
  }
  EXPECT_TRUE(ok) << "P lost symmetry or definiteness at t = " << static_cast<double>(t) * 1e-9 << " s";
  EXPECT_TRUE(std::isfinite(max_var));
  EXPECT_GT(n.still_periods(), 20U);  // stops were found by the detector alone (80 in the script)
}

// NEES on the digital twin: the square with stops at the corners, simulated with the error sources the
// filter models exactly (white noise, bias random walk; no quantisation, RC lag, spikes or per-unit
// scale errors), from the first frame with the nominal calibration, the stops signalled by still events
// (the filter is under test, not the detector). Over N seeded runs the mean NEES of
// (p, v, psi) at the end of every leg and stop must lie inside the two-sided 95 % chi-square bounds.
TEST(PlanarEkfLong, NeesWithinChiSquareBoundsOnTheTwin) {
  const sensor::TestBedConfig tb = io::load_testbed("testbed-2007");
  sim::ErrorSwitches sw = sim::ErrorSwitches::none();
  sw.white_noise = true;
  sw.random_walk = true;
  const sim::ErrorParams par{};
  nav::NavConfig cfg = experiment::twin_nav_config(tb, sw, par);
  cfg.aiding.zupt_sigma_mps = 1e-4;  // the stops of this twin are exact
  sim::SquareParams sq;
  sq.side_m = 0.91;
  sq.leg_duration_s = 6.0;
  sq.corner_stop_s = 3.0;
  sq.common.preroll_s = 5.0;
  sq.common.postroll_s = 5.0;
  sq.common.vibration = sim::Vibration::none();
  const std::shared_ptr<const sim::Trajectory> traj = sim::make_square(sq);
  const auto frames = sim::expected_frames(traj->duration_s() - 1.0, tb.sample_interval_s);
  // Mid-leg (p, v, psi: 5 degrees of freedom) and mid-stop (p, psi: 3; the velocity error is then
  // exactly zero in this idealised twin, below what the zero-velocity sigma admits).
  const std::vector<double> check_s{8.0, 12.5, 17.0, 21.5, 26.0, 30.5, 35.0, 39.5};
  const std::size_t runs = 200;
  std::vector<double> nees_sum(check_s.size(), 0.0), dof(check_s.size(), 0.0);
  const Layout layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  pl::InitialSigma s0;
  s0.b_a_mps2 = 1e-5;  // the bias walk starts at zero at t = 0
  s0.b_g_radps = 1e-6;
  for (std::size_t r = 0; r < runs; ++r) {
    sim::SimConfig sc;
    sc.switches = sw;
    sc.params = par;
    sc.seed = sim::derive_seed(77, r);
    sim::TestBedSimulator simu(tb, traj, sc);
    std::vector<Frame> fr(frames);
    std::vector<sim::TruthState> truth(frames);
    ASSERT_EQ(simu.generate(frames, fr.data(), truth.data()), frames);
    nav::ImuConverter conv(layout, cfg.front_end, "twin");
    nav::ImuCalibration cal;
    cal.acc_zero_V = Eigen::Vector3d::Constant(tb.accelerometer.zero_V.nominal());
    cal.gyro_zero_V = Eigen::Vector3d::Constant(tb.gyroscope.zero_V.nominal());
    conv.set_calibration(cal);
    nav::PlanarEkfNavigator n(cfg, s0);
    nav::NavInit init;
    init.t_ns = fr[0].t_ns;
    n.reset(init);
    std::size_t next = 0;
    bool still = false;
    for (std::size_t k = 0; k < frames && next < check_s.size(); ++k) {
      if (truth[k].still != still) {
        still = truth[k].still;
        if (still) n.still_start(fr[k].t_ns);
        else n.still_end(fr[k].t_ns);
      }
      n.push(conv.convert(fr[k]));
      if (k == 0) continue;
      const sim::TruthState& tr = truth[k - 1];  // the despiked state is one sample behind
      if (tr.t_s < check_s[next]) continue;
      const pl::State& x = n.filter();
      Eigen::Matrix<double, 5, 1> e;
      e << tr.p_nb_n.x() - truth[0].p_nb_n.x() - x.p_nb_n.x(), tr.p_nb_n.y() - truth[0].p_nb_n.y() - x.p_nb_n.y(),
          tr.v_nb_n.x() - x.v_nb_n.x(), tr.v_nb_n.y() - x.v_nb_n.y(), tr.heading_rad - x.psi_nb;
      Eigen::MatrixXd P = x.P.topLeftCorner<5, 5>();
      Eigen::VectorXd ev = e;
      if (tr.still) {  // drop the velocity rows
        Eigen::Matrix<double, 3, 5> S = Eigen::Matrix<double, 3, 5>::Zero();
        S(0, 0) = S(1, 1) = S(2, 4) = 1.0;
        P = S * P * S.transpose();
        ev = S * e;
      }
      dof[next] = static_cast<double>(ev.size());
      nees_sum[next] += ev.dot(P.ldlt().solve(ev));
      ++next;
    }
    ASSERT_EQ(next, check_s.size());
  }
  const double N = static_cast<double>(runs);
  for (std::size_t i = 0; i < check_s.size(); ++i) {
    const double mean = nees_sum[i] / N;
    const double lo = chi2_quantile(dof[i] * N, -1.96) / N, hi = chi2_quantile(dof[i] * N, 1.96) / N;
    EXPECT_GT(mean, lo) << "t = " << check_s[i] << " s, dof " << dof[i];
    EXPECT_LT(mean, hi) << "t = " << check_s[i] << " s, dof " << dof[i];
  }
}

// On ADC data (the samples carry counts) the detector's sigmas and the white densities are floored at
// one count of the front end: a unit at rest whose bias sits on a count boundary toggles by one count
// (0.048 m/s^2, 0.39 deg/s), which against the default sigmas (about 2.4 mm/s^2 and 0.25 mrad/s at
// 6 Hz) is hundreds of sigma of "motion". The run flow's configuration (record, run, process) takes
// this detector in counts, adc_planar_detector.
TEST(PlanarEkf, OnAdcDataTheStillnessTestIsInCountsOfTheFrontEnd) {
  const sensor::TestBedConfig tb = io::load_testbed("testbed-2007");
  nav::NavConfig cfg;  // as the run flow's (tests/run: RunConfig::nav_config)
  cfg.front_end = nav::front_end(legacy::params_from_testbed(tb));
  cfg.detector = pl::adc_planar_detector(cfg.front_end);
  const pl::AdcCount lsb = pl::adc_count(cfg.front_end);
  EXPECT_NEAR(lsb.acc_mps2, 5.0 / 1023.0 * 9.80665, 1e-9);  // 4.888 mV at 1000 mV/g
  EXPECT_NEAR(lsb.gyro_radps, 5.0 / 1023.0 / 0.0125 * M_PI / 180.0, 1e-9);  // 0.391 deg/s
  EXPECT_EQ(cfg.detector.kind, "shoe");
  EXPECT_DOUBLE_EQ(cfg.detector.sigma_a_mps2, lsb.acc_mps2);
  const auto rest = [&](nav::NavConfig c, bool counts) {
    nav::PlanarEkfNavigator n(c);
    n.reset(nav::NavInit{});
    std::size_t still = 0;
    for (int k = 0; k < 120; ++k) {
      // A bias on a count boundary: x toggles by one count every other sample, the gyro every third.
      nav::ImuSample s = planar_sample(std::int64_t{k} * 165'000'000, (k % 2) * lsb.acc_mps2, 0.0,
                                       (k % 3 == 0) * lsb.gyro_radps);
      if (counts) {
        s.acc_counts = Eigen::Vector3d(512.0 + k % 2, 512.0, 0.0);
        s.gyro_counts = Eigen::Vector3d(0.0, 0.0, 512.0 + (k % 3 == 0));
      }
      n.push(s);
      still += n.state().still ? 1 : 0;
    }
    return std::pair{still, n.state().p_nb_n.head<2>().norm()};
  };
  nav::NavConfig plain;  // the defaults, detector shoe
  plain.detector = nav::DetectorConfig{};
  plain.detector.kind = "shoe";
  plain.detector.window = 3;
  plain.detector.threshold = 2.0;
  plain.front_end = cfg.front_end;
  const auto [still_counts, p_counts] = rest(plain, true);
  const auto [still_si, p_si] = rest(plain, false);
  EXPECT_GT(still_counts, 100U);  // still nearly throughout
  EXPECT_LT(p_counts, 0.01);
  EXPECT_LT(still_si, 10U);       // the same numbers without counts: every toggle is motion
  const auto [still_run, p_run] = rest(cfg, true);
  EXPECT_GT(still_run, 100U);
  EXPECT_LT(p_run, 0.01);
}

// A turn that begins inside a detected stop (a stage resting, then turning at a constant rate) ends the
// stop at its first sample: the zero-angular-rate innovation is refused instead of putting the turn
// rate into the gyro bias (which would then be integrated through the whole turn).
TEST(PlanarEkf, ATurnOnsetEndsADetectedStopWithoutCorruptingTheGyroBias) {
  nav::NavConfig c = quiet_config();
  c.aiding.zaru_sigma_radps = 1e-4;
  nav::PlanarEkfNavigator n(c);
  n.reset(nav::NavInit{});
  std::int64_t t = 0;
  const std::int64_t dt = 10'000'000;
  for (int k = 0; k < 100; ++k, t += dt) n.push(planar_sample(t, 0.0, 0.0, 0.0));
  ASSERT_TRUE(n.state().still);
  const double rate = 0.001;  // 0.06 deg/s: the window test (sigma 1 mrad/s, threshold 2) still says still
  for (int k = 0; k < 1000; ++k, t += dt) n.push(planar_sample(t, 0.0, 0.0, rate));
  EXPECT_NEAR(n.filter().b_g, 0.0, 1e-4);
  EXPECT_NEAR(n.state().psi_nb, rate * 10.0, 0.05 * rate * 10.0);
}
