#pragma once
// The report's test plan (section 6, Tables 5-14) as seeded Monte Carlo experiments over simulated
// units (memsnav::sim::TestBedSimulator: each run draws its own unit within the datasheet tolerances),
// processed by the report's legacy pipeline (5.2) or another method. Pure: no I/O; the CLI
// (memsnav experiment) prints tables/JSON and draws figures through io/experiment_report.hpp.
// Determinism: run r of an experiment uses seed sim::derive_seed(seed, r) for its unit and noise, so the
// same (experiment, runs, seed, method, profile) gives bit-identical results on one build.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "memsnav/sensor/profile.hpp"
#include "memsnav/sim/error_model.hpp"
#include "memsnav/theory/error_growth.hpp"

namespace memsnav::experiment {

/// How a simulated recording is turned into a final position/heading: one of the report's legacy
/// variants (bias and threshold policies around the legacy navigator), or any navigator of
/// nav::navigator_names() by name (bias from the 50 + 50 calibration points, no threshold).
enum class Variant {
  legacy,              ///< report 5.2 as the report ran each test: threshold 0.15 m/s^2 where it was on
                       ///< (Tables 5, 7, 8), off where it was off (initial test, 6.6); bias from 50 points
                       ///< (gyro first, then accelerometers, 5.3)
  legacy_threshold,    ///< legacy with the 0.15 m/s^2 threshold forced on in every case
  legacy_nothreshold,  ///< legacy with the threshold forced off in every case
  whole_bias,          ///< legacy, no threshold, bias = mean of the whole data record (oracle; 6.6)
  recal_50,            ///< legacy, no threshold, bias re-estimated from each 50-point block (oracle for
                       ///< still data; 6.6 "recalibrating every 50 points")
  navigator,           ///< a navigator by name ("planar"; "modern" is the planar navigator's older name)
};
struct Method {
  Variant variant = Variant::legacy;
  std::string name = "legacy";       ///< as printed in results ("legacy", "recal-50", "modern", "planar")
  std::string navigator = "legacy";  ///< navigator that integrates (nav::make_navigator)
};
/// The legacy variant with its name (Variant::navigator gives the planar navigator as "planar").
Method method(Variant v);
/// A method by name: the legacy variants, "modern" (= planar), or any navigator name; nullopt if unknown.
std::optional<Method> parse_method(std::string_view name);
/// Every accepted name: the legacy variants, "modern", then the navigators not already listed.
const std::vector<std::string>& method_names();
/// One-line description of a method (for --help and the docs).
std::string method_description(const Method& m);

/// Experiment names: stationary, rotary, track-1d, planar-2d, bias-analysis, spec-tests (and "all").
const std::vector<std::string>& experiment_names();

/// Distribution of one quantity over the runs.
struct Stat {
  std::size_t n = 0;
  double mean = 0.0;      ///< mean of the values
  double std = 0.0;       ///< sample standard deviation (n - 1)
  double mean_abs = 0.0;  ///< mean of |value|
  double p50_abs = 0.0;   ///< percentiles of |value| (linear interpolation)
  double p90_abs = 0.0;
  double p95_abs = 0.0;
  double max_abs = 0.0;
  double min = 0.0;
  double max = 0.0;
  double zero_fraction = 0.0;  ///< fraction of |value| < 1e-3 of the unit (the report's "0.000" runs)
};
/// Statistics of `values` (empty -> all zero). Percentiles of |value| sorted, linear interpolation.
Stat compute_stat(const std::vector<double>& values);
/// Percentile p (0..100) of already sorted values, linear interpolation.
double percentile_sorted(const std::vector<double>& sorted, double p);

/// One simulated quantity of a case (a column of the report's table).
struct Metric {
  std::string key;    ///< machine name, with unit suffix ("x_final_m")
  std::string label;  ///< table header ("X final")
  std::string unit;   ///< "m", "deg", "%", "V", "mV/(deg/s)"
  std::vector<double> values;  ///< one per run
  Stat stat;
};

/// One configuration of an experiment (e.g. "threshold on, 1 Hz capacitors").
struct Case {
  std::string name;
  std::string method;     ///< method name used
  std::string profile;    ///< test-bed profile name
  std::string report_ref; ///< "Table 5" etc. or "" when the report has no counterpart
  std::vector<Metric> metrics;
  const Metric* find(std::string_view key) const;
};

/// Time series of one run (for figures): data samples after calibration.
struct Trace {
  std::size_t run = 0;
  std::string case_name;
  std::vector<double> t_s;                        ///< since the first data sample, s
  std::vector<double> x_m, y_m, heading_deg;      ///< estimate, n frame
  std::vector<double> true_x_m, true_y_m, true_heading_deg;
  std::vector<double> acc_x_counts, acc_y_counts, gyro_counts;  ///< raw samples
};

/// Spread of the error over the runs against time, with the theory curves beside it.
struct Envelope {
  std::string case_name;
  std::vector<double> t_s;                 ///< nominal time of step k (k * dt), s
  std::vector<double> x_std_m, x_p05_m, x_p95_m;   ///< MC: std and 5/95 % percentiles of x error, m
  std::vector<double> heading_std_deg, heading_p05_deg, heading_p95_deg;
  std::vector<double> theory_x_sigma_m;            ///< exact legacy sigma of every modelled stationary
                                                   ///< component (white, quantisation, bias instability)
  std::vector<double> theory_x_white_m;            ///< datasheet white noise only (with 50-point bias)
  std::vector<double> theory_heading_sigma_deg;
  std::vector<double> theory_heading_white_deg;
};

/// Closed-form numbers printed beside the Monte Carlo (end of the record).
struct TheoryRow {
  std::string term;   ///< "accel white (datasheet)", ...
  std::string formula;
  double value = 0.0;
  std::string unit;
};

struct Result {
  std::string experiment;
  std::string description;
  std::size_t runs = 0;
  std::uint64_t seed = 0;
  std::string method;   ///< method of the main case
  std::string profile;
  std::vector<Case> cases;
  /// Spec keys first (e.g. stationary: mean_abs_x_m, mean_abs_y_m, mean_abs_heading_deg), in order.
  std::vector<std::pair<std::string, double>> summary;
  std::vector<TheoryRow> theory;
  std::vector<Trace> traces;
  std::vector<Envelope> envelopes;
  std::vector<std::string> notes;
};

struct Options {
  std::size_t runs = 100;
  std::uint64_t seed = 1;
  std::optional<Method> method;        ///< nullopt: the experiment's default (legacy)
  sensor::TestBedConfig testbed;       ///< final configuration (testbed-2007)
  sensor::TestBedConfig testbed_initial;  ///< initial test (testbed-2007-initial), for stationary
  sim::ErrorSwitches switches = sim::ErrorSwitches::report_2007();
  sim::ErrorParams params{};
  std::size_t trace_runs = 5;          ///< runs whose time series are kept (figures)
  bool envelopes = true;               ///< keep per-step errors of every run for the envelopes
  /// Navigator methods: signal the trajectory's still periods as still_start/still_end events (an
  /// operator's button at each stop) instead of leaving the stops to the navigator's own detection.
  bool still_events = false;
  /// A second method processed on the same simulated recordings (stationary, rotary, planar-2d): its
  /// cases are added as "<case> [<name>]" and its 95 % figures as "<name>_..." summary keys beside the
  /// main method's (which then gain their 95 % keys too). nullopt: the main method only.
  std::optional<Method> beside;
  /// Progress (done, total) for stderr; may be empty.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// Run one experiment by name (not "all"). Throws std::invalid_argument for an unknown name or runs == 0.
Result run_experiment(const std::string& name, const Options& opt);

/// Theory of the free-integration error for a configuration: the components of the stationary error
/// model as sampled (SI), per accelerometer axis and for the gyro.
struct ModelNoise {
  std::vector<theory::NoiseComponent> accel_white;  ///< datasheet white noise through the RC filter
  std::vector<theory::NoiseComponent> accel_all;    ///< + quantisation (when dithered) + bias instability
  std::vector<theory::NoiseComponent> gyro_white;
  std::vector<theory::NoiseComponent> gyro_all;
};
ModelNoise model_noise(const sensor::TestBedConfig& tb, const sim::ErrorSwitches& sw, const sim::ErrorParams& p);

}  // namespace memsnav::experiment
