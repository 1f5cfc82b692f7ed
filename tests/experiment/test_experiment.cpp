// Tests of the experiments (report section 6 as Monte Carlo), the theory module and the report data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "memsnav/core/error.hpp"
#include "memsnav/experiment/methods.hpp"
#include "memsnav/experiment/monte_carlo.hpp"
#include "memsnav/io/experiment_report.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/theory/error_growth.hpp"
#include "scratch.hpp"
#include "cli_run.hpp"

namespace ex = memsnav::experiment;
namespace th = memsnav::theory;
namespace fs = std::filesystem;

namespace {

// stdout of `memsnav ARGS` (stderr dropped); *status gets the exit status.
std::string run_cli(const std::string& args, int* status = nullptr) {
  const auto r = memsnav::test::run_memsnav(args, memsnav::test::Streams::stdout_only);
  if (status) *status = r.rc;
  return r.out;
}

fs::path report_dir() { return fs::path(MEMSNAV_SOURCE_DIR) / "data" / "report-2007"; }

ex::Options base_options(std::size_t runs, std::uint64_t seed) {
  ex::Options o;
  o.runs = runs;
  o.seed = seed;
  o.testbed = memsnav::io::load_testbed("testbed-2007");
  o.testbed_initial = memsnav::io::load_testbed("testbed-2007-initial");
  o.trace_runs = 0;
  o.envelopes = false;
  return o;
}

// Wilson-Hilferty quantile of chi-square with nu degrees of freedom at standard-normal z.
double chi2_quantile(double nu, double z) {
  const double a = 2.0 / (9.0 * nu);
  return nu * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Theory against hand values.

TEST(Theory, ClosedFormsMatchHandValues) {
  EXPECT_NEAR(th::position_sigma_white(0.1, 100.0), 0.1 * 1000.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(th::position_from_bias(0.01, 60.0), 18.0, 1e-12);
  EXPECT_NEAR(th::heading_sigma_white(0.02, 100.0), 0.2, 1e-12);
  EXPECT_NEAR(th::heading_from_bias(0.001, 50.0), 0.05, 1e-12);
  EXPECT_NEAR(th::quantisation_sigma(1.0), 0.288675134595, 1e-12);
  EXPECT_NEAR(th::random_walk_coefficient(th::white(1.0), 0.25), 0.5, 1e-12);
  // ADXL203 110 ug/sqrt(Hz) through a 1 Hz RC, sampled every 0.165 s.
  const double n = 110e-6 * 9.80665;
  const auto c = th::rc_filtered(n, 1.0, 0.165);
  EXPECT_NEAR(c.sigma_si, n * std::sqrt(std::numbers::pi / 2.0), 1e-15);
  EXPECT_NEAR(c.sigma_si, 1.35198e-3, 1e-7);
  EXPECT_NEAR(c.rho, 0.354614, 1e-6);
  // N^2 = dt sigma^2 (1 + rho) / (1 - rho) = pi dt f_c (1 + rho) / (1 - rho) * n^2 / 2 = 1.0880 * n^2 / 2 here.
  EXPECT_NEAR(std::pow(th::random_walk_coefficient(c, 0.165), 2) / (n * n / 2.0), 1.0880, 1e-4);
  // dt -> 0 tends to the continuous n / sqrt(2).
  const auto fine = th::rc_filtered(n, 1.0, 1e-4);
  EXPECT_NEAR(th::random_walk_coefficient(fine, 1e-4) / (n / std::sqrt(2.0)), 1.0, 1e-4);
  EXPECT_THROW(th::rc_filtered(-1.0, 1.0, 0.1), std::invalid_argument);
  EXPECT_THROW(th::random_walk_coefficient(th::NoiseComponent{1.0, 1.0}, 0.1), std::invalid_argument);
}

TEST(Theory, LegacyDiscreteSumsMatchHandFormulas) {
  const double s = 0.05, dt = 0.2;
  const std::size_t K = 120, M = 50;
  // Bias known (no calibration): Var X_k = s^2 dt^4 (k^3/3 - k/12); Var G_k = s^2 dt^2 k.
  const th::LegacyPlan known{dt, 0, K + 1};
  const auto px = th::legacy_position_sigma({th::white(s)}, known);
  const auto ph = th::legacy_heading_sigma({th::white(s)}, known);
  const double k = static_cast<double>(K);
  EXPECT_NEAR(px[K], s * dt * dt * std::sqrt(k * k * k / 3.0 - k / 12.0), 1e-12);
  EXPECT_NEAR(ph[K], s * dt * std::sqrt(k), 1e-12);
  EXPECT_EQ(px[0], 0.0);
  // With an M-point calibration before the data: + (dt^2 k^2/2)^2 s^2 / M and + dt^2 k^2 s^2 / M.
  const th::LegacyPlan cal{dt, M, K + 1};
  const auto cx = th::legacy_position_sigma({th::white(s)}, cal);
  const auto ch = th::legacy_heading_sigma({th::white(s)}, cal);
  const double m = static_cast<double>(M);
  EXPECT_NEAR(cx[K] * cx[K], s * s * (std::pow(dt, 4) * (k * k * k / 3.0 - k / 12.0) + std::pow(dt * dt * k * k / 2.0, 2) / m), 1e-12);
  EXPECT_NEAR(ch[K] * ch[K], s * s * dt * dt * (k + k * k / m), 1e-12);
  // Constant residual bias: exactly b T^2 / 2 and b T.
  EXPECT_NEAR(th::legacy_position_bias(0.01, cal)[K], 0.5 * 0.01 * std::pow(dt * k, 2), 1e-12);
  EXPECT_NEAR(th::legacy_heading_bias(0.01, cal)[K], 0.01 * dt * k, 1e-12);
  // Long records of AR(1) noise: heading variance per unit time -> N^2 of random_walk_coefficient.
  const auto ar = th::NoiseComponent{0.01, 0.6};
  const th::LegacyPlan lng{0.1, 0, 3001};
  const double T = 0.1 * 3000.0;
  EXPECT_NEAR(th::legacy_heading_sigma({ar}, lng).back() / th::heading_sigma_white(th::random_walk_coefficient(ar, 0.1), T),
              1.0, 2e-3);
}

TEST(Theory, FromTestbedProfile) {
  const auto tb = memsnav::io::load_testbed("testbed-2007");
  const auto t = th::theory_from_testbed(tb);
  EXPECT_NEAR(t.dt_s, 0.165, 1e-12);
  EXPECT_NEAR(t.accel.bandwidth_hz, 1.0 / (2.0 * std::numbers::pi * 32e3 * 4.7e-6), 1e-6);
  EXPECT_NEAR(t.gyro.bandwidth_hz, 1.0 / (2.0 * std::numbers::pi * 180e3 * 0.88e-6), 1e-6);
  EXPECT_NEAR(t.accel.lsb_si, 5.0 / 1023.0 * 9.80665, 1e-9);             // 1 count = 4.888 mg
  EXPECT_NEAR(t.gyro.lsb_si, 5.0 / 1023.0 / 0.0125 * std::numbers::pi / 180.0, 1e-9);  // 0.391 deg/s
  const auto ti = th::theory_from_testbed(memsnav::io::load_testbed("testbed-2007-initial"));
  EXPECT_GT(ti.accel.N_si_sqrt_s / t.accel.N_si_sqrt_s, 4.0);  // aliasing without the 1 Hz capacitors
}

// ---------------------------------------------------------------------------------------------------
// Statistics and methods.

TEST(Stats, MeanStdPercentiles) {
  const auto s = ex::compute_stat({1.0, -2.0, 3.0, -4.0, 0.0});
  EXPECT_EQ(s.n, 5U);
  EXPECT_NEAR(s.mean, -0.4, 1e-12);
  EXPECT_NEAR(s.mean_abs, 2.0, 1e-12);
  EXPECT_NEAR(s.std, std::sqrt(((1.4 * 1.4) + (1.6 * 1.6) + (3.4 * 3.4) + (3.6 * 3.6) + (0.4 * 0.4)) / 4.0), 1e-12);
  EXPECT_NEAR(s.p50_abs, 2.0, 1e-12);
  EXPECT_NEAR(s.p90_abs, 3.6, 1e-12);
  EXPECT_NEAR(s.max_abs, 4.0, 1e-12);
  EXPECT_NEAR(s.zero_fraction, 0.2, 1e-12);
  EXPECT_EQ(ex::compute_stat({}).n, 0U);
}

TEST(Methods, BiasEstimatorsAndIntegrators) {
  // 100 calibration frames at 512 counts, then 200 data frames with +2 counts on X (a residual bias
  // of 2 counts after calibration): legacy gives b T^2/2, whole-bias and recal-50 remove it.
  ex::Recording rec;
  const std::size_t M = 50, N = 200;
  for (std::size_t i = 0; i < 2 * M + N; ++i) {
    rec.t_ns.push_back(static_cast<std::int64_t>(i) * 165'000'000);
    rec.acc_x_counts.push_back(i < 2 * M ? 512.0 : 514.0);
    rec.acc_y_counts.push_back(511.0);
    rec.gyro_counts.push_back(520.0);
  }
  const memsnav::legacy::Params p;
  const double b = 2.0 * 5.0 / 1023.0 * 9.80665, T = 0.165 * static_cast<double>(N - 1);
  const auto l = ex::process(rec, ex::method(ex::Variant::legacy_nothreshold), p, M, 0.0);
  EXPECT_NEAR(l.x_m.back(), 0.5 * b * T * T, 1e-6);
  EXPECT_NEAR(l.y_m.back(), 0.0, 1e-12);
  EXPECT_NEAR(ex::process(rec, ex::method(ex::Variant::whole_bias), p, M, 0.0).x_m.back(), 0.0, 1e-9);
  EXPECT_NEAR(ex::process(rec, ex::method(ex::Variant::recal_50), p, M, 0.0).x_m.back(), 0.0, 1e-9);
  // 2 counts = 0.096 m/s^2 < 0.15: the threshold eats it.
  EXPECT_EQ(ex::process(rec, ex::method(ex::Variant::legacy_threshold), p, M, 0.0).x_m.back(), 0.0);
  // modern (trapezoid) and legacy agree for a constant acceleration without rotation.
  EXPECT_NEAR(ex::process(rec, *ex::parse_method("modern"), p, M, 0.0).x_m.back(), 0.5 * b * T * T, 1e-6);
  EXPECT_THROW(ex::process(ex::Recording{}, ex::method(ex::Variant::legacy), p, M, 0.0), std::invalid_argument);
  EXPECT_TRUE(ex::parse_method("recal-50").has_value());
  EXPECT_FALSE(ex::parse_method("nope").has_value());
  for (const auto& n : ex::method_names()) EXPECT_EQ(ex::parse_method(n)->name, n);
}

// ---------------------------------------------------------------------------------------------------
// Report data matches the report.

TEST(ReportData, TablesSpotCheck) {
  const auto t = memsnav::io::load_report_tables(report_dir());
  ASSERT_TRUE(t.count("table05_stationary"));
  const auto& t5 = t.at("table05_stationary");
  ASSERT_EQ(t5.rows.size(), 15U);
  EXPECT_DOUBLE_EQ(t5.rows[2][1], -0.21626);
  EXPECT_DOUBLE_EQ(t5.rows[2][2], 2.16446);
  EXPECT_DOUBLE_EQ(t5.rows[12][3], -9.156627);
  const auto s5 = memsnav::io::report_summary("stationary", t);
  const auto get = [](const auto& v, const std::string& k) {
    for (const auto& [kk, vv] : v)
      if (kk == k) return vv;
    ADD_FAILURE() << "missing " << k;
    return 0.0;
  };
  // The text's means follow from the rows (6.2): 0.684 m, 1.0004 m; 4.4278 deg quoted vs 4.4258 from rows.
  EXPECT_NEAR(get(s5, "mean_abs_x_m"), 0.684, 5e-4);
  EXPECT_NEAR(get(s5, "mean_abs_y_m"), 1.0004, 1e-4);
  EXPECT_NEAR(get(s5, "mean_abs_heading_deg"), 4.4258, 1e-4);
  EXPECT_NEAR(get(s5, "quoted_mean_abs_heading_deg"), 4.4278, 1e-9);
  EXPECT_NEAR(get(s5, "zero_fraction_x"), 0.4, 1e-12);
  const auto s6 = memsnav::io::report_summary("rotary", t);
  EXPECT_NEAR(get(s6, "max_pct_error"), 15.6, 0.05);  // test 5, 6.3
  const auto& t6 = t.at("table06_rotary");
  EXPECT_DOUBLE_EQ(t6.rows[4][2], -75.95476);
  const auto s7 = memsnav::io::report_summary("track-1d", t);
  EXPECT_NEAR(get(s7, "max_pct_error"), 140.8, 0.1);  // test 13: "141 %"
  const auto& t8 = t.at("table08_planar_2d");
  EXPECT_DOUBLE_EQ(t8.rows[13][2], -9.19892);
  const auto s8 = memsnav::io::report_summary("planar-2d", t);
  EXPECT_NEAR(get(s8, "mean_final_error_m"), (std::hypot(10.9875, 1.52258) + std::hypot(5.89317, 9.13806) +
                                              std::hypot(17.814, 1.58804) + std::hypot(9.19892, 5.86668)) / 4.0, 1e-9);
  const auto& sp = t.at("tables09_14_spec_tests");
  EXPECT_DOUBLE_EQ(sp.quote("t9_acc1_x_ave_V"), 2.512);
  EXPECT_DOUBLE_EQ(sp.quote("t12_acc2_y_plus1g_V"), 3.45);
  EXPECT_NEAR(sp.quote("t13_difference_V") / 2.0 * 1000.0, sp.quote("t13_sensitivity_mV_per_dps"), 1e-3);
  EXPECT_DOUBLE_EQ(sp.quote("t14_st2_difference_V"), 0.78);
  EXPECT_DOUBLE_EQ(t.at("section66_bias_analysis").quote("final_software_bias_m"), -53.197);
}

TEST(ReportData, BadFileNamesLineAndKey) {
  const memsnav::test::ScratchDir scratch("badtable");
  const fs::path dir = scratch.path();
  std::ofstream(dir / "bad.yaml") << "format_version: 1\ntype: report-table\nname: x\ntable: T\nsection: s\n"
                                     "title: t\ncolumns: [a, b]\nrows:\n  - [1, 2]\n  - [1, abc]\n";
  try {
    memsnav::io::load_report_tables(dir);
    FAIL() << "expected InputError";
  } catch (const memsnav::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:10"), std::string::npos) << e.what();
    EXPECT_EQ(e.field(), "rows[2]");
  }
}

// ---------------------------------------------------------------------------------------------------
// Experiments.

TEST(Experiment, EveryExperimentRunsWithAllSummaryKeys) {
  const auto opt = base_options(3, 11);
  const std::map<std::string, std::vector<std::string>> required{
      {"stationary", {"mean_abs_x_m", "mean_abs_y_m", "mean_abs_heading_deg"}},
      {"rotary", {"mean_abs_error_deg", "max_pct_error"}},
      {"planar-2d", {"mean_final_error_m"}},
      {"track-1d", {"mean_abs_along_error_m", "max_pct_error"}},
      {"bias-analysis", {"software_bias_mean_abs_x_m", "whole_bias_mean_abs_x_m", "recal_50_mean_abs_x_m"}},
      {"spec-tests", {"acc_x_zero_ave_V", "gyro_sensitivity_mV_per_dps", "st1_difference_V"}}};
  for (const auto& name : ex::experiment_names()) {
    const auto r = ex::run_experiment(name, opt);
    EXPECT_EQ(r.runs, 3U);
    EXPECT_FALSE(r.cases.empty()) << name;
    for (const auto& c : r.cases)
      for (const auto& m : c.metrics) EXPECT_EQ(m.values.size(), 3U) << name << " " << m.key;
    for (const auto& key : required.at(name)) {
      bool found = false;
      for (const auto& [k, v] : r.summary)
        if (k == key) {
          found = true;
          EXPECT_TRUE(std::isfinite(v)) << name << " " << key;
        }
      EXPECT_TRUE(found) << name << " missing " << key;
    }
  }
  EXPECT_THROW(ex::run_experiment("nope", opt), std::invalid_argument);
  auto zero = opt;
  zero.runs = 0;
  EXPECT_THROW(ex::run_experiment("stationary", zero), std::invalid_argument);
}

TEST(Experiment, SpecTestsWithinDatasheet) {
  // Units are drawn within the datasheet tolerances, so the measured zero and sensitivities must fall
  // inside them (minus the ADC's and noise's small share).
  const auto r = ex::run_experiment("spec-tests", base_options(20, 5));
  const auto* z = r.cases[0].find("acc_x_zero_ave_V");
  const auto* s = r.cases[0].find("acc_x_sensitivity_mV_per_g");
  const auto* g = r.cases[0].find("gyro_sensitivity_mV_per_dps");
  ASSERT_TRUE(z && s && g);
  for (double v : z->values) EXPECT_TRUE(v > 2.39 && v < 2.61) << v;
  for (double v : s->values) EXPECT_TRUE(v > 950.0 && v < 1050.0) << v;
  for (double v : g->values) EXPECT_TRUE(v > 10.5 && v < 14.5) << v;
}

// The simulator is validated by theory: with only the datasheet white noise (through the RC filter,
// no quantisation, fixed interval), the spread of the final position and heading over the runs must
// match the exact legacy-sum sigma within the chi-square bound for the number of runs.
TEST(Experiment, SimulatedSpreadMatchesTheory) {
  auto opt = base_options(300, 2024);
  opt.switches = memsnav::sim::ErrorSwitches::none();
  opt.switches.white_noise = true;
  opt.switches.output_filter = true;
  opt.method = ex::method(ex::Variant::legacy_nothreshold);
  const auto r = ex::run_experiment("stationary", opt);
  const double nu = static_cast<double>(opt.runs - 1);
  const double lo = chi2_quantile(nu, -3.29) / nu, hi = chi2_quantile(nu, 3.29) / nu;  // p = 0.001 two-sided
  const auto mn_final = ex::model_noise(opt.testbed, opt.switches, opt.params);
  const auto mn_init = ex::model_noise(opt.testbed_initial, opt.switches, opt.params);
  struct Check { std::size_t c; const char* key; double sigma; };
  const th::LegacyPlan plan{0.165, 50, 250};
  const std::vector<Check> checks{
      {0, "x_final_m", th::legacy_position_sigma(mn_final.accel_white, plan).back()},
      {0, "y_final_m", th::legacy_position_sigma(mn_final.accel_white, plan).back()},
      {0, "heading_final_deg", th::legacy_heading_sigma(mn_final.gyro_white, plan).back() * 180.0 / std::numbers::pi},
      {2, "x_final_m", th::legacy_position_sigma(mn_init.accel_white, plan).back()},
      {2, "heading_final_deg", th::legacy_heading_sigma(mn_init.gyro_white, plan).back() * 180.0 / std::numbers::pi},
  };
  for (const auto& ck : checks) {
    const auto* m = r.cases[ck.c].find(ck.key);
    ASSERT_NE(m, nullptr);
    const double ratio = m->stat.std * m->stat.std / (ck.sigma * ck.sigma);
    EXPECT_GT(ratio, lo) << r.cases[ck.c].name << " " << ck.key << " sim std " << m->stat.std << " theory " << ck.sigma;
    EXPECT_LT(ratio, hi) << r.cases[ck.c].name << " " << ck.key << " sim std " << m->stat.std << " theory " << ck.sigma;
  }
  // And the theory is not trivially wide: the initial test's sigma is several times the final one.
  EXPECT_GT(checks[3].sigma / checks[0].sigma, 4.0);
}

// ---------------------------------------------------------------------------------------------------
// CLI: JSON shape, determinism, figures.

TEST(ExperimentCli, JsonShapeAndDeterminism) {
  int st = 0;
  const std::string a = run_cli("experiment stationary --runs 3 --seed 7 --json", &st);
  ASSERT_EQ(st, 0) << a;
  const std::string b = run_cli("experiment stationary --runs 3 --seed 7 --json");
  const std::string c = run_cli("experiment stationary --runs 3 --seed 8 --json");
  EXPECT_EQ(a, b);  // byte for byte
  EXPECT_NE(a, c);
  const auto j = nlohmann::json::parse(a);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"experiment", "runs", "seed", "summary", "report"}));
  EXPECT_EQ(j["experiment"], "stationary");
  EXPECT_EQ(j["runs"], 3);
  EXPECT_EQ(j["seed"], 7);
  for (const char* k : {"mean_abs_x_m", "mean_abs_y_m", "mean_abs_heading_deg"}) {
    EXPECT_TRUE(j["summary"][k].is_number()) << k;
    EXPECT_TRUE(j["report"][k].is_number()) << k;
  }
  EXPECT_NEAR(j["report"]["mean_abs_x_m"].get<double>(), 0.684, 5e-4);
  const auto r = nlohmann::json::parse(run_cli("experiment rotary --runs 3 --seed 7 --json"));
  EXPECT_TRUE(r["summary"]["mean_abs_error_deg"].is_number());
  EXPECT_TRUE(r["summary"]["max_pct_error"].is_number());
  const auto p = nlohmann::json::parse(run_cli("experiment planar-2d --runs 3 --seed 7 --json"));
  EXPECT_TRUE(p["summary"]["mean_final_error_m"].is_number());
}

TEST(ExperimentCli, BadArgumentsAreUsageErrors) {
  // An unknown name or an out-of-range value on the command line: exit 64 (README, exit status).
  int st = 0;
  run_cli("experiment nosuch --runs 3", &st);
  EXPECT_EQ(st, 64);
  run_cli("experiment stationary --runs 3 --method nosuch", &st);
  EXPECT_EQ(st, 64);
  run_cli("experiment stationary --runs 0", &st);
  EXPECT_EQ(st, 64);
}

TEST(ExperimentCli, PlotsWritePng) {
  if (!memsnav::io::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  const memsnav::test::ScratchDir scratch("plots");
  const fs::path dir = scratch / "plots";
  int st = 0;
  run_cli("experiment stationary --runs 3 --seed 3 --plots " + dir.string(), &st);
  ASSERT_EQ(st, 0);
  for (const char* f : {"stationary_trajectories.png", "stationary_sensors.png", "stationary_error_growth.png",
                        "stationary_final_error_hist.png"}) {
    const fs::path p = dir / f;
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream in(p, std::ios::binary);
    char magic[4] = {};
    in.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << p;
    EXPECT_GT(fs::file_size(p), 5000U) << p;
  }
}

// ---------------------------------------------------------------------------------------------------
// The planar error-state filter on the digital twin, beside the report's legacy method (issue 9).

namespace {

double summary_of(const ex::Result& r, const std::string& key) {
  for (const auto& [k, v] : r.summary)
    if (k == key) return v;
  ADD_FAILURE() << r.experiment << ": no summary key " << key;
  return std::nan("");
}

ex::Options ekf_options(std::size_t runs, std::uint64_t seed) {
  auto o = base_options(runs, seed);
  o.method = ex::parse_method("planar-ekf");
  o.beside = ex::method(ex::Variant::legacy);
  return o;
}

}  // namespace

TEST(PlanarEkfExperiment, BesideLegacyUsesTheSameRecordings) {
  const auto o = ekf_options(4, 21);
  const auto r = ex::run_experiment("stationary", o);
  const auto l = ex::run_experiment("stationary", base_options(4, 21));
  ASSERT_EQ(r.cases.size(), l.cases.size() + 1);
  EXPECT_EQ(r.cases.back().name, l.cases.front().name + " [legacy]");
  EXPECT_DOUBLE_EQ(summary_of(r, "legacy_mean_abs_x_m"), summary_of(l, "mean_abs_x_m"));
  EXPECT_EQ(r.method, "planar-ekf");
  // Without beside the result has exactly the legacy method's keys (its JSON stays as it was).
  for (const auto& [k, v] : l.summary) EXPECT_EQ(k.find("legacy_"), std::string::npos) << k;
}

// The report's Tables 5 and 8 redone with the filter over 60 seeded units. Stationary (250 points,
// ~41 s, the filter finds the stillness itself): drift below 1 cm in 95 % of runs, legacy metres off.
// The 0.91 m square with 3 s stops, the stops signalled as still events (0.5 s after each stop): the
// estimate goes round the square (its farthest point near the 1.29 m far corner) and ends within 1 m
// in 95 % of runs, over ten times closer than legacy. Issue 9's 10 cm is not reached: the twin's
// assumed accelerometer bias instability (4 mg, 10 s) wanders during each 6 s leg (docs/nav_planar.md).
TEST(PlanarEkfExperimentLong, StationaryAndSquareNinetyFifthPercentiles) {
  auto o = ekf_options(60, 1);
  const auto st = ex::run_experiment("stationary", o);
  EXPECT_LT(summary_of(st, "p95_radial_m"), 0.01);
  EXPECT_GT(summary_of(st, "legacy_p95_radial_m"), 0.5);
  o.still_events = true;
  const auto sq = ex::run_experiment("planar-2d", o);
  EXPECT_LT(summary_of(sq, "p95_final_error_m"), 1.0);
  EXPECT_LT(10.0 * summary_of(sq, "p95_final_error_m"), summary_of(sq, "legacy_p95_final_error_m"));
  EXPECT_NEAR(summary_of(sq, "mean_reach_m"), std::hypot(0.91, 0.91), 0.5);
}

// +-90 deg on the stage: the filter's heading is the gyro's integral between the stops, so the
// 45 s turn keeps the gyro's bias wander and scale-factor spread (docs/nav_planar.md); it must still
// beat the legacy method's 95th percentile on the same recordings.
TEST(PlanarEkfExperimentLong, RotaryBeatsLegacy) {
  const auto r = ex::run_experiment("rotary", ekf_options(60, 1));
  EXPECT_LT(summary_of(r, "p95_abs_error_deg"), summary_of(r, "legacy_p95_abs_error_deg"));
}

TEST(PlanarEkfExperimentCli, PrintsBesideLegacy) {
  int st = 0;
  const std::string txt = run_cli("experiment planar-2d --runs 3 --seed 5 --method planar-ekf", &st);
  ASSERT_EQ(st, 0) << txt;
  EXPECT_NE(txt.find("square [legacy]"), std::string::npos) << txt;
  const auto j = nlohmann::json::parse(run_cli("experiment planar-2d --runs 3 --seed 5 --method planar-ekf --json"));
  EXPECT_TRUE(j["summary"]["legacy_p95_final_error_m"].is_number());
  EXPECT_EQ(j["summary"]["method"], "planar-ekf");
  const auto e = nlohmann::json::parse(
      run_cli("experiment planar-2d --runs 3 --seed 5 --method planar-ekf --still-events --json", &st));
  EXPECT_EQ(st, 0);
  EXPECT_TRUE(e["summary"]["p95_final_error_m"].is_number());
}
