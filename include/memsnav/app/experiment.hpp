#pragma once
// The `experiment` job: the report's test plan (section 6) as seeded Monte Carlo over simulated units
// (experiment::run_experiment), with the report's published tables beside it and optional figures.
// Any navigator is a method (experiment::parse_method): the processing goes through the Navigator seam.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/experiment/monte_carlo.hpp"
#include "memsnav/io/experiment_report.hpp"

namespace memsnav::app {

struct ExperimentRequest {
  std::string name;                                 ///< experiment (experiment::experiment_names()) or "all"
  std::size_t runs = 100;                           ///< simulated units per case, >= 1
  std::uint64_t seed = 1;                           ///< run r uses derive_seed(seed, r)
  std::string method;                               ///< experiment::method_names(); empty = each experiment's default
  bool still_events = false;                        ///< navigator methods: stops signalled as still events
  std::string profile = "testbed-2007";             ///< test bed of the final configuration
  std::string initial_profile = "testbed-2007-initial";  ///< test bed of the initial test (stationary)
  std::string errors = "report";                    ///< simulator error set: report, all, none
  std::vector<std::string> switches;                ///< NAME=on|off overrides of single error switches
  std::optional<double> spike_probability;          ///< per sample and channel, 0..1
  std::optional<std::filesystem::path> plots;       ///< write figures into this folder
  std::string format = "png";                       ///< figure format: png or svg
  std::size_t traces = 5;                           ///< runs per case drawn in the trajectory figure
  std::optional<std::filesystem::path> report_dir;  ///< the report's tables (default: bundled data/report-2007)
  ProgressFn progress;                              ///< ("experiment NAME", runs done, runs total)
};

struct ExperimentResult {
  std::vector<experiment::Result> results;           ///< one per experiment, in order
  std::map<std::string, io::ReportTable> tables;     ///< the report's tables, for printing beside the results
  std::vector<std::filesystem::path> figures;        ///< files written (plots)
};

/// Run the job. RequestError names the refused field ("name", "runs", "method", "errors", "switches[2]",
/// "spike_probability", "format"); InputError for bad profile or table files.
ExperimentResult run_experiments(const ExperimentRequest& request);

}  // namespace memsnav::app
