// The test-bed simulator: determinism, the ideal analog chain, per-unit draws, clipping, timing, and
// the statistics of the noise models against the datasheet profile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "memsnav/core/time.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/sim/rng.hpp"
#include "sim_helpers.hpp"

using namespace memsnav;
using namespace memsnav::sim;
using simtest::testbed;

namespace {
std::shared_ptr<const Trajectory> still(double duration_s) { return make_stationary(duration_s); }
double volts_per_count() { return testbed().adc.volts_per_count(); }
}  // namespace

TEST(Simulator, LayoutAndInfo) {
  TestBedSimulator sim(testbed(), still(10), simtest::config(ErrorSwitches::all_on()));
  const Layout& L = sim.layout();
  ASSERT_GE(L.size(), 4u);
  EXPECT_EQ(L.channels[0].name, "acc_x_counts");
  EXPECT_EQ(L.channels[1].name, "acc_y_counts");
  EXPECT_EQ(L.channels[2].name, "gyro_z_counts");
  EXPECT_EQ(L.channels[3].name, "gyro_temp_counts");
  ASSERT_EQ(L.size(), 5u) << "supply ripple on -> supply_V channel";
  EXPECT_EQ(L.channels[4].name, "supply_V");
  EXPECT_EQ(sim.info().device, "sim:stationary seed=7");
  EXPECT_NEAR(sim.info().rate_hz, 1.0 / 0.165, 1e-9);
  TestBedSimulator sim2(testbed(), still(10), simtest::config(ErrorSwitches::report_2007()));
  EXPECT_EQ(sim2.layout().size(), 4u);
}

TEST(Simulator, SameSeedSameFramesDifferentSeedDifferent) {
  auto tr = std::shared_ptr<const Trajectory>(make_named("square"));
  const auto a = simtest::run(testbed(), tr, simtest::config(ErrorSwitches::all_on(), 11));
  const auto b = simtest::run(testbed(), tr, simtest::config(ErrorSwitches::all_on(), 11));
  const auto c = simtest::run(testbed(), tr, simtest::config(ErrorSwitches::all_on(), 12));
  ASSERT_EQ(a.frames.size(), b.frames.size());
  ASSERT_GT(a.frames.size(), 400u);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    ASSERT_EQ(a.frames[i].t_ns, b.frames[i].t_ns);
    for (std::size_t ch = 0; ch < 5; ++ch) ASSERT_EQ(a.frames[i].value[ch], b.frames[i].value[ch]) << i << " " << ch;
    if (i < c.frames.size() && (a.frames[i].t_ns != c.frames[i].t_ns || a.frames[i].value[2] != c.frames[i].value[2]))
      ++differ;
  }
  EXPECT_GT(differ, a.frames.size() / 2);
  // Different unit index: a different physical unit.
  SimConfig u1 = simtest::config(ErrorSwitches::all_on(), 11);
  u1.unit_index = 1;
  TestBedSimulator s0(testbed(), tr, simtest::config(ErrorSwitches::all_on(), 11)), s1(testbed(), tr, u1);
  EXPECT_NE(s0.unit().acc_x.zero_V, s1.unit().acc_x.zero_V);
  // Bulk path == next().
  TestBedSimulator s2(testbed(), tr, simtest::config(ErrorSwitches::all_on(), 11));
  std::vector<Frame> buf(a.frames.size() + 10);
  std::vector<TruthState> tb(buf.size());
  ASSERT_EQ(s2.generate(buf.size(), buf.data(), tb.data()), a.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    ASSERT_EQ(buf[i].value[0], a.frames[i].value[0]);
    ASSERT_EQ(tb[i].t_s, a.truth[i].t_s);
  }
}

TEST(Simulator, OneSwitchDoesNotChangeTheOthersRandomNumbers) {
  ErrorSwitches base = ErrorSwitches::none();
  base.white_noise = true;
  ErrorSwitches with_spikes = base;
  with_spikes.noise_spikes = true;
  ErrorSwitches with_bias = base;
  with_bias.unit_bias = true;
  auto tr = still(2000);
  const auto a = simtest::run(testbed(), tr, simtest::config(base));
  const auto b = simtest::run(testbed(), tr, simtest::config(with_spikes));
  const auto c = simtest::run(testbed(), tr, simtest::config(with_bias));
  ASSERT_EQ(a.frames.size(), b.frames.size());
  std::size_t spikes = 0;
  TestBedSimulator sc(testbed(), tr, simtest::config(with_bias));
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    if (a.frames[i].value[1] != b.frames[i].value[1]) ++spikes;
    // unit_bias only shifts the level: the noise is the same numbers.
    const double d0 = (c.frames[i].value[0] - a.frames[i].value[0]) * volts_per_count();
    ASSERT_NEAR(d0, sc.unit().acc_x.zero_V - 2.5, 1e-9);
  }
  // Spikes change only a few samples (p = 0.008 per sample).
  EXPECT_GT(spikes, 30u);
  EXPECT_LT(spikes, 200u);
}

TEST(Simulator, AllSwitchesOffGiveTheExactIdealAnalogChain) {
  const auto& cfg = testbed();
  const double k = 1023.0 / 5.0;  // counts per volt
  {
    const auto r = simtest::run(cfg, still(30), simtest::config(ErrorSwitches::none()));
    for (const auto& f : r.frames) {
      ASSERT_EQ(f.value[0], 2.5 * k);
      ASSERT_EQ(f.value[1], 2.5 * k);
      ASSERT_EQ(f.value[2], 2.5 * k);
      ASSERT_NEAR(f.value[3], (2.5 + 0.0084 * (298.15 - 298.0)) * k, 1e-9);  // TEMP pin at 25 degC
      ASSERT_EQ(f.t_ns % 165'000'000, 0);  // exact 0.165 s intervals
    }
  }
  for (const char* name : {"cart-x", "cart-y", "rotary", "square"}) {
    auto tr = std::shared_ptr<const Trajectory>(make_named(name));
    const auto r = simtest::run(cfg, tr, simtest::config(ErrorSwitches::none()));
    double max_rate = 0.0, max_acc = 0.0;
    for (std::size_t i = 0; i < r.frames.size(); ++i) {
      const TruthState& s = r.truth[i];
      const double c = std::cos(s.heading_rad), sn = std::sin(s.heading_rad);
      const double fx = c * s.a_nb_n.x() + sn * s.a_nb_n.y(), fy = -sn * s.a_nb_n.x() + c * s.a_nb_n.y();
      ASSERT_NEAR(r.frames[i].value[0], (2.5 + 1.0 / units::kStandardGravity * fx) * k, 1e-9) << name;
      ASSERT_NEAR(r.frames[i].value[1], (2.5 + 1.0 / units::kStandardGravity * fy) * k, 1e-9) << name;
      ASSERT_NEAR(r.frames[i].value[2], (2.5 + 0.0125 * units::radps_to_dps(s.yaw_rate_radps)) * k, 1e-9) << name;
      max_rate = std::max(max_rate, std::fabs(s.yaw_rate_radps));
      max_acc = std::max(max_acc, std::hypot(fx, fy));
    }
    EXPECT_GT(max_rate + max_acc, 0.01) << name << ": the scenario moves";
  }
}

TEST(Simulator, UnitDrawsStayWithinDatasheetLimits) {
  const auto& cfg = testbed();
  const auto& A = cfg.accelerometer;
  const auto& G = cfg.gyroscope;
  std::vector<double> zeros, sens;
  for (std::uint64_t u = 0; u < 400; ++u) {
    Engine e = make_engine(99, 64 * u);
    const UnitDraw d = draw_unit(cfg, ErrorSwitches::all_on(), ErrorParams{}, e);
    for (const ChannelDraw* c : {&d.acc_x, &d.acc_y}) {
      ASSERT_TRUE(A.zero_V.within(c->zero_V)) << c->zero_V;
      ASSERT_TRUE(A.sensitivity_V_per_si.within(c->sensitivity_V_per_si));
      ASSERT_TRUE(A.zero_tempco_V_per_K.within(c->zero_tempco_V_per_K));
      ASSERT_LE(std::fabs(c->nonlinearity_frac_fs), A.nonlinearity_frac_fs.max);
      zeros.push_back(c->zero_V);
      sens.push_back(c->sensitivity_V_per_si);
    }
    ASSERT_TRUE(G.sensitivity_V_per_si.within(d.gyro.sensitivity_V_per_si));
    ASSERT_LE(std::fabs(d.cross_xy_frac), A.cross_axis_frac.max);
    ASSERT_LE(std::fabs(d.cross_yx_frac), A.cross_axis_frac.max);
    ASSERT_LE(std::fabs(d.misalign_rad), A.alignment_error_rad);
    ASSERT_LE(std::fabs(d.tilt_pitch_rad), ErrorParams{}.tilt_max_rad);
    ASSERT_NEAR(d.gyro_g_sens_si, G.g_sensitivity_si_per_mps2, 1e-15);
  }
  // A real spread: sigma = (max - min) / 6 before truncation.
  EXPECT_NEAR(std::sqrt(simtest::variance(zeros)), (A.zero_V.max - A.zero_V.min) / 6.0, 0.004);
  EXPECT_NEAR(simtest::mean(sens), A.sensitivity_V_per_si.typ, 0.003 * A.sensitivity_V_per_si.typ);
  // Off: nominal.
  Engine e = make_engine(99, 0);
  const UnitDraw d = draw_unit(cfg, ErrorSwitches::none(), ErrorParams{}, e);
  EXPECT_EQ(d.acc_x.zero_V, A.zero_V.typ);
  EXPECT_EQ(d.gyro.sensitivity_V_per_si, G.sensitivity_V_per_si.typ);
}

TEST(Simulator, ClippingAtTheRailsAndTheAdc) {
  sensor::TestBedConfig cfg = testbed();
  cfg.accelerometer.zero_V = {sensor::kNaN, 4.9, sensor::kNaN};  // beyond the 4.5 V output swing
  cfg.gyroscope.zero_V = {sensor::kNaN, 0.05, sensor::kNaN};     // below the 0.25 V swing
  ErrorSwitches sw = ErrorSwitches::none();
  sw.adc_clipping = true;
  sw.adc_quantisation = true;
  auto r = simtest::run(cfg, still(5), simtest::config(sw));
  ASSERT_FALSE(r.frames.empty());
  for (const auto& f : r.frames) {
    EXPECT_EQ(f.value[0], std::floor(cfg.accelerometer.swing_high_V / 5.0 * 1023.0 + 0.5));
    EXPECT_EQ(f.value[2], std::floor(cfg.gyroscope.swing_low_V / 5.0 * 1023.0 + 0.5));
    EXPECT_TRUE(f.is_saturated(0));
    EXPECT_TRUE(f.is_saturated(2));
  }
  // The ADC's own range: a 2 V reference saturates at full scale.
  sensor::TestBedConfig cfg2 = testbed();
  cfg2.adc.vref_V = 2.0;
  r = simtest::run(cfg2, still(5), simtest::config(sw));
  for (const auto& f : r.frames) {
    EXPECT_EQ(f.value[0], 1023.0);
    EXPECT_TRUE(f.is_saturated(0));
  }
  // Without clipping the same chain goes beyond the rails.
  sw.adc_clipping = false;
  r = simtest::run(cfg2, still(5), simtest::config(sw));
  EXPECT_GT(r.frames[0].value[0], 1023.0);
  EXPECT_EQ(r.frames[0].saturated, 0u);
}

TEST(Simulator, TimingStatisticsMatchTheReport) {
  ErrorSwitches sw = ErrorSwitches::none();
  sw.timing_jitter = true;
  sw.timing_gaps = true;
  SimConfig sc = simtest::config(sw, 5);
  const auto r = simtest::run(testbed(), still(20000 * 0.165), sc);
  const double p = sc.timing.gap_probability;
  const double regular = (0.165 - p * 0.26) / (1 - p);
  std::size_t gaps = 0, n = 0;
  double sum = 0.0, max_jit = 0.0;
  for (std::size_t i = 1; i < r.frames.size(); ++i) {
    const double dt = dt_seconds(r.frames[i - 1].t_ns, r.frames[i].t_ns);
    sum += dt;
    ++n;
    if (dt > 0.2) {
      ++gaps;
      ASSERT_LE(std::fabs(dt - 0.26), 0.001 + 1e-9);
    } else {
      max_jit = std::max(max_jit, std::fabs(dt - regular));
    }
  }
  const double mean = sum / static_cast<double>(n);
  // Mean: the uniform jitter has sd 1 ms / sqrt(3), gaps add binomial spread.
  const double se = std::sqrt((1e-6 / 3.0 + p * (1 - p) * 0.095 * 0.095) / static_cast<double>(n));
  EXPECT_NEAR(mean, 0.165, 5 * se);
  EXPECT_LE(max_jit, 0.001 + 1e-9);
  EXPECT_GT(max_jit, 0.00095);
  const double expect_gaps = p * static_cast<double>(n);
  EXPECT_NEAR(static_cast<double>(gaps), expect_gaps, 5 * std::sqrt(expect_gaps));
}

// ---------------------------------------------------------------------------------------------------
// Noise statistics against the profile.

namespace {
struct StillStats {
  double var_V2[3];
  double rho1[3];
  std::size_t n;
};
StillStats still_stats(const sensor::TestBedConfig& cfg, const ErrorSwitches& sw, std::size_t frames,
                       std::uint64_t seed, TestBedSimulator** keep = nullptr) {
  auto tr = still(static_cast<double>(frames) * 0.165);
  auto r = simtest::run(cfg, tr, simtest::config(sw, seed), frames);
  StillStats s{};
  s.n = r.frames.size();
  const double vpc = cfg.adc.volts_per_count();
  for (std::size_t ch = 0; ch < 3; ++ch) {
    auto v = r.channel(ch);
    for (double& x : v) x *= vpc;
    s.var_V2[ch] = simtest::variance(v);
    s.rho1[ch] = simtest::autocorr(v, 1);
  }
  (void)keep;
  return s;
}
}  // namespace

TEST(NoiseModel, WhiteNoiseThroughTheRcFilterHasTheDatasheetVariance) {
  ErrorSwitches sw = ErrorSwitches::none();
  sw.white_noise = true;
  sw.output_filter = true;
  const auto& cfg = testbed();
  const std::size_t N = 40000;
  const StillStats s = still_stats(cfg, sw, N, 21);
  TestBedSimulator probe(cfg, still(1), simtest::config(sw, 21));
  const double dens[3] = {cfg.accelerometer.noise_density_si_per_sqrt_hz, cfg.accelerometer.noise_density_si_per_sqrt_hz,
                          cfg.gyroscope.noise_density_si_per_sqrt_hz};
  const double S[3] = {cfg.accelerometer.sensitivity_V_per_si.typ, cfg.accelerometer.sensitivity_V_per_si.typ,
                       cfg.gyroscope.sensitivity_V_per_si.typ};
  const double fc[3] = {probe.accel_bandwidth_hz(), probe.accel_bandwidth_hz(), probe.gyro_bandwidth_hz()};
  EXPECT_NEAR(fc[0], 1.0 / (2 * units::kPi * 32e3 * 4.7e-6), 1e-9);
  EXPECT_NEAR(fc[2], 1.0 / (2 * units::kPi * 180e3 * 0.88e-6), 1e-9);
  for (int ch = 0; ch < 3; ++ch) {
    const double expect = dens[ch] * dens[ch] * units::kPi / 2.0 * fc[ch] * S[ch] * S[ch];
    // The samples are AR(1) with rho = exp(-T/tau): Var(s^2) = 2 sigma^4 / N (1 + rho^2) / (1 - rho^2).
    const double rho = std::exp(-0.165 * 2 * units::kPi * fc[ch]);
    const double rel_sd = std::sqrt(2.0 / static_cast<double>(s.n) * (1 + rho * rho) / (1 - rho * rho));
    EXPECT_NEAR(s.var_V2[ch] / expect, 1.0, 4 * rel_sd) << "channel " << ch;
    EXPECT_NEAR(s.rho1[ch], rho, 4.0 / std::sqrt(static_cast<double>(s.n))) << "channel " << ch;
  }
}

TEST(NoiseModel, FilterOffGivesIndependentSamplesOfTheSameVariance) {
  ErrorSwitches sw = ErrorSwitches::none();
  sw.white_noise = true;
  const auto& cfg = testbed();
  const StillStats s = still_stats(cfg, sw, 40000, 22);
  TestBedSimulator probe(cfg, still(1), simtest::config(sw, 22));
  for (int ch = 0; ch < 3; ++ch) {
    const double expect = probe.white_sigma_V(ch) * probe.white_sigma_V(ch);
    EXPECT_NEAR(s.var_V2[ch] / expect, 1.0, 4 * std::sqrt(2.0 / static_cast<double>(s.n)));
    EXPECT_NEAR(s.rho1[ch], 0.0, 4.0 / std::sqrt(static_cast<double>(s.n)));
  }
}

TEST(NoiseModel, QuantisationAddsQSquaredOverTwelveAndAliasingFollowsTheCapacitor) {
  // The eval-board capacitors (40 Hz gyro) with 6 Hz sampling: noise about one LSB, so the quantised
  // variance is sigma^2 + q^2/12 (Sheppard); the 1 Hz capacitors cut the noise by sqrt(40).
  ErrorSwitches sw = ErrorSwitches::none();
  sw.white_noise = true;
  sw.output_filter = true;
  sw.adc_quantisation = true;
  const auto& cfg = simtest::testbed_initial();
  const StillStats s = still_stats(cfg, sw, 40000, 23);
  TestBedSimulator probe(cfg, still(1), simtest::config(sw, 23));
  const double q = cfg.adc.volts_per_count();
  const double sig2 = probe.white_sigma_V(2) * probe.white_sigma_V(2);
  ASSERT_GT(std::sqrt(sig2), 0.8 * q) << "the premise: noise about an LSB";
  const double expect = sig2 + q * q / 12.0;
  EXPECT_NEAR(s.var_V2[2] / expect, 1.0, 4 * std::sqrt(2.0 / static_cast<double>(s.n)));
  EXPECT_NEAR(s.rho1[2], 0.0, 0.03) << "40 Hz noise sampled at 6 Hz is white (aliased)";
  // Aliasing: the sampled white-noise sigma scales with sqrt(f_c).
  ErrorSwitches nq = sw;
  nq.adc_quantisation = false;
  const StillStats wide = still_stats(cfg, nq, 20000, 24);
  const StillStats narrow = still_stats(testbed(), nq, 20000, 24);
  TestBedSimulator pf(testbed(), still(1), simtest::config(nq, 24));
  const double ratio = std::sqrt(wide.var_V2[0] / narrow.var_V2[0]);
  EXPECT_NEAR(ratio, std::sqrt(probe.accel_bandwidth_hz() / pf.accel_bandwidth_hz()), 0.1 * ratio);
  EXPECT_GT(ratio, 5.0);
}

TEST(NoiseModel, AllanSlopesWhiteMinusHalfRandomWalkPlusHalf) {
  const auto& cfg = testbed();
  {
    ErrorSwitches sw = ErrorSwitches::none();
    sw.white_noise = true;
    auto r = simtest::run(cfg, still(65536 * 0.165), simtest::config(sw, 31));
    const double slope = simtest::adev_slope(r.channel(2), {1, 2, 4, 8, 16, 32, 64, 128, 256});
    EXPECT_NEAR(slope, -0.5, 0.05);
    // With the 1 Hz filter the correlation flattens the shortest taus only; beyond ~10 tau it is -1/2.
    sw.output_filter = true;
    r = simtest::run(cfg, still(65536 * 0.165), simtest::config(sw, 31));
    EXPECT_NEAR(simtest::adev_slope(r.channel(2), {8, 16, 32, 64, 128, 256}), -0.5, 0.06);
  }
  {
    ErrorSwitches sw = ErrorSwitches::none();
    sw.random_walk = true;
    SimConfig sc = simtest::config(sw, 32);
    sc.params.gyro_random_walk_V_per_sqrt_s = 0.05;  // many LSB: no quantisation involved anyway
    auto r = simtest::run(cfg, still(65536 * 0.165), sc);
    const double slope = simtest::adev_slope(r.channel(2), {2, 4, 8, 16, 32, 64, 128, 256, 512});
    EXPECT_NEAR(slope, 0.5, 0.08);
    // Level: sigma_A(tau) = K sqrt(tau / 3) for rate random walk.
    const double tau = 64 * 0.165;
    EXPECT_NEAR(simtest::adev(r.channel(2), 64) * cfg.adc.volts_per_count(), 0.05 * std::sqrt(tau / 3.0),
                0.2 * 0.05 * std::sqrt(tau / 3.0));
  }
}

TEST(NoiseModel, BiasInstabilityIsGaussMarkovWithTheAssumedParameters) {
  ErrorSwitches sw = ErrorSwitches::none();
  sw.bias_instability = true;
  SimConfig sc = simtest::config(sw, 41);
  const auto& cfg = testbed();
  auto r = simtest::run(cfg, still(60000 * 0.165), sc);
  auto v = r.channel(0);
  for (double& x : v) x *= cfg.adc.volts_per_count();
  const double sb = sc.params.accel_bias_instability_V, tc = sc.params.bias_correlation_s;
  // ~ 60000 * 0.165 / (2 tc) independent stretches.
  const double neff = 60000 * 0.165 / (2 * tc);
  EXPECT_NEAR(std::sqrt(simtest::variance(v)), sb, 4 * sb / std::sqrt(2 * neff));
  const std::size_t lag = static_cast<std::size_t>(tc / 0.165 / 2);
  EXPECT_NEAR(simtest::autocorr(v, lag), std::exp(-static_cast<double>(lag) * 0.165 / tc), 0.1);
  // Report 6.6: successive 50-point biases jump by a few mV.
  double sum_jump = 0.0;
  std::size_t njump = 0;
  for (std::size_t k = 0; k + 100 <= v.size(); k += 50) {
    double m1 = 0, m2 = 0;
    for (std::size_t i = 0; i < 50; ++i) {
      m1 += v[k + i] / 50;
      m2 += v[k + 50 + i] / 50;
    }
    sum_jump += std::fabs(m2 - m1);
    ++njump;
  }
  const double mean_jump_mV = units::V_to_mV(sum_jump / static_cast<double>(njump));
  EXPECT_GT(mean_jump_mV, 1.5);  // 2.5 mV expected from sigma 4 mV, 10 s
  EXPECT_LT(mean_jump_mV, 4.0);
}

TEST(NoiseModel, SpikesAreRareAndLargeLikeFigure41) {
  ErrorSwitches sw = ErrorSwitches::none();
  sw.noise_spikes = true;
  SimConfig sc = simtest::config(sw, 51);
  const auto r = simtest::run(testbed(), still(25000 * 0.165), sc);
  const auto y = r.channel(1);
  const double S = testbed().accelerometer.sensitivity_V_per_si.typ;
  std::size_t big = 0;
  for (double c : y) {
    const double a = (c * testbed().adc.volts_per_count() - 2.5) / S;
    if (std::fabs(a) > 1e-12) {
      EXPECT_GE(std::fabs(a), 0.15 - 1e-9);
      EXPECT_LE(std::fabs(a), 0.40 + 1e-9);
      ++big;
    }
  }
  const double expect = sc.params.spike_probability * static_cast<double>(y.size());
  EXPECT_NEAR(static_cast<double>(big), expect, 5 * std::sqrt(expect));
}

TEST(ErrorModels, BoardTiltLeaksGravityAndTemperatureActsThroughTempcos) {
  const auto& cfg = testbed();
  ErrorSwitches sw = ErrorSwitches::none();
  sw.board_tilt = true;
  TestBedSimulator sim(cfg, still(10), simtest::config(sw, 61));
  Frame f;
  ASSERT_TRUE(sim.next(f));
  const double th = sim.unit().tilt_pitch_rad, ph = sim.unit().tilt_roll_rad;
  ASSERT_NE(th, 0.0);
  const double g = units::kStandardGravity, S = cfg.accelerometer.sensitivity_V_per_si.typ;
  EXPECT_NEAR(f.value[0] * cfg.adc.volts_per_count(), 2.5 + S * g * std::sin(th), 1e-12);
  EXPECT_NEAR(f.value[1] * cfg.adc.volts_per_count(), 2.5 - S * g * std::cos(th) * std::sin(ph), 1e-12);

  sw = ErrorSwitches::none();
  sw.temperature = true;
  SimConfig sc = simtest::config(sw, 62);
  TestBedSimulator ts(cfg, still(2000), sc);
  std::vector<Frame> fr(12000);
  const std::size_t n = ts.generate(fr.size(), fr.data());
  ASSERT_GT(n, 10000u);
  const TemperatureModel& tm = sc.params.temperature;
  const double T_end = tm.at(ns_to_seconds(fr[n - 1].t_ns));
  EXPECT_NEAR(T_end - tm.at(0), tm.warmup_rise_K * (1 - std::exp(-ns_to_seconds(fr[n - 1].t_ns) / tm.warmup_tau_s)), 1e-9);
  const double ztc = ts.unit().acc_x.zero_tempco_V_per_K;
  ASSERT_NE(ztc, 0.0);
  EXPECT_NEAR((fr[n - 1].value[0] - fr[0].value[0]) * cfg.adc.volts_per_count(), ztc * (T_end - tm.at(0)), 1e-9);
  // TEMP pin: 8.4 mV/K through the ADC.
  EXPECT_NEAR((fr[n - 1].value[3] - fr[0].value[3]) * cfg.adc.volts_per_count(), 0.0084 * (T_end - tm.at(0)), 1e-9);
}

TEST(ErrorModels, SupplyRippleIsRatiometricAndAppearsOnTheSupplyChannel) {
  const auto& cfg = testbed();
  ErrorSwitches sw = ErrorSwitches::none();
  sw.supply_ripple = true;
  SimConfig sc = simtest::config(sw, 71);
  sc.params.adc_ratiometric = false;
  auto r = simtest::run(cfg, still(500), sc);
  ASSERT_EQ(r.frames[0].value.size() >= 5, true);
  std::vector<double> vs, ax, gz;
  for (const auto& f : r.frames) {
    vs.push_back(f.value[4]);
    ax.push_back(f.value[0] * cfg.adc.volts_per_count());
    gz.push_back(f.value[2] * cfg.adc.volts_per_count());
  }
  EXPECT_NEAR(simtest::mean(vs), 5.0, 0.002);
  const double expect_sd = std::sqrt(0.01 * 0.01 / 2 + 0.002 * 0.002);
  EXPECT_NEAR(std::sqrt(simtest::variance(vs)), expect_sd, 0.15 * expect_sd);
  // Without the filter the ADXL203 output follows Vs/2: half the ripple; the gyro barely moves.
  EXPECT_NEAR(std::sqrt(simtest::variance(ax)), 0.5 * 0.01 / std::sqrt(2.0), 0.1 * 0.005);
  EXPECT_LT(std::sqrt(simtest::variance(gz)), 0.2 * std::sqrt(simtest::variance(ax)));
}

TEST(ErrorModels, GyroSeesAccelerationThroughItsGSensitivity) {
  const auto& cfg = testbed();
  ErrorSwitches sw = ErrorSwitches::none();
  sw.gyro_g_sensitivity = true;
  auto tr = std::shared_ptr<const Trajectory>(make_named("cart-x"));
  TestBedSimulator sim(cfg, tr, simtest::config(sw, 81));
  Frame f;
  double worst = 0.0;
  while (sim.next(f)) {
    const TruthState& s = sim.truth();
    const double rate = (f.value[2] * cfg.adc.volts_per_count() - 2.5) / cfg.gyroscope.sensitivity_V_per_si.typ;
    const double expect = sim.unit().gyro_g_sens_si * sim.unit().gyro_g_dir[0] * s.a_nb_n.x() +
                          sim.unit().gyro_g_sens_si * sim.unit().gyro_g_dir[1] * s.a_nb_n.y();
    worst = std::max(worst, std::fabs(rate - expect));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(Simulator, BadConfigurationThrows) {
  sensor::TestBedConfig cfg = testbed();
  cfg.accel_C_F = sensor::kNaN;
  EXPECT_THROW(TestBedSimulator(cfg, still(1), simtest::config(ErrorSwitches::none())), std::invalid_argument);
  SimConfig sc = simtest::config(ErrorSwitches::all_on());
  sc.timing.gap_probability = 1.0;
  EXPECT_THROW(TestBedSimulator(testbed(), still(1), sc), std::invalid_argument);
  sc = simtest::config(ErrorSwitches::all_on());
  sc.params.filter_substeps = 0;
  EXPECT_THROW(TestBedSimulator(testbed(), still(1), sc), std::invalid_argument);
  EXPECT_THROW(TestBedSimulator(testbed(), nullptr, sc), std::invalid_argument);
  ErrorSwitches s;
  EXPECT_FALSE(s.set("no_such_switch", true));
  EXPECT_TRUE(s.set("white_noise", true));
  EXPECT_TRUE(s.get("white_noise"));
  EXPECT_THROW((void)s.get("nope"), std::invalid_argument);
  EXPECT_EQ(ErrorSwitches::names().size(), 17u);
}

TEST(Simulator, SubstepsConvergeToTheFineSolution) {
  // The FOH sub-steps resolve the vibration better: results with 4 and 32 sub-steps agree closely,
  // 1 sub-step differs more.
  ErrorSwitches sw = ErrorSwitches::none();
  sw.output_filter = true;
  auto tr = std::shared_ptr<const Trajectory>(make_named("cart-x"));
  auto with = [&](int S) {
    SimConfig sc = simtest::config(sw, 91);
    sc.params.filter_substeps = S;
    return simtest::run(testbed(), tr, sc).channel(0);
  };
  const auto a1 = with(1), a4 = with(4), a32 = with(32);
  double d1 = 0, d4 = 0;
  for (std::size_t i = 0; i < a1.size(); ++i) {
    d1 = std::max(d1, std::fabs(a1[i] - a32[i]));
    d4 = std::max(d4, std::fabs(a4[i] - a32[i]));
  }
  EXPECT_LT(d4, d1);
  EXPECT_LT(d4, 0.5);  // counts
}
