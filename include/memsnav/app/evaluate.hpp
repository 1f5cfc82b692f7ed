#pragma once
// The `evaluate` job: app::navigate over many recordings with one method and one configuration, the
// evaluation metrics per file (nav/evaluation.hpp) and their statistics over the files (mean, median,
// 95th percentile). A recording that carries its own reference (a PyShoe .mat: gt) is compared with it;
// other references are given per file.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/navigate.hpp"
#include "memsnav/nav/evaluation.hpp"

namespace memsnav::app {

struct EvaluateRequest {
  std::vector<std::string> sources;  ///< io::open_source specs, evaluated in order
  /// Reference per source, in the same order (a file io::read_reference_track reads: .mat, .pos,
  /// trajectory CSV), "" for none; empty vector: each source's own reference where it has one.
  std::vector<std::string> references;
  NavigateRequest navigate;  ///< method, configuration, table options (source/outputs ignored)
  ProgressFn progress;       ///< ("evaluate FILE", files done, files)
};

/// One recording's figures. Optional ones are nullopt when they do not apply (no reference, nothing
/// travelled, no still time).
struct EvaluateRow {
  std::string source;
  std::string reference;  ///< file of the reference, "" when none
  std::size_t samples = 0;
  double duration_s = 0.0;                        ///< s
  double distance_travelled_m = 0.0;              ///< m
  double return_to_start_m = 0.0;                 ///< |p_end - p_start|, m
  std::optional<double> return_to_start_percent;  ///< % of the distance travelled
  std::optional<double> armse_2d_m;               ///< PyShoe-aligned 2-D ARMSE against the reference, m
  std::optional<double> final_error_xy_m;         ///< horizontal error at the last reference point, m
  /// deg/min: the course drift against the reference when there is one, else the heading change while
  /// still (nav/evaluation.hpp).
  std::optional<double> heading_drift_deg_per_min;
  std::optional<double> stance_fraction;  ///< 0..1
  std::optional<std::size_t> steps;
  /// The data publisher's own 2-D ARMSE for this trial, m (PyShoe: trial_error with SHOE at its per-trial
  /// optimal threshold), when the reference carries one.
  std::optional<double> published_armse_m;
  /// Detector "auto": the SHOE threshold chosen for this recording (statistic units, nav/zupt_tuning.hpp).
  std::optional<double> detector_threshold;
};

/// Statistics of one column over the files that have it.
struct EvaluateColumn {
  std::string name;  ///< "armse_2d_m", "return_to_start_m", ...
  nav::Stats stats;
};

struct EvaluateResult {
  std::string method;
  std::vector<EvaluateRow> rows;
  std::vector<EvaluateColumn> summary;  ///< every numeric column of EvaluateRow, in its order
  std::vector<std::string> notes;       ///< the navigate notes, prefixed with the file
};

/// Run the job. RequestError ("sources" when empty, "references" when the count differs from the
/// sources, and navigate's fields); InputError naming the file for bad data.
EvaluateResult evaluate(const EvaluateRequest& request);

}  // namespace memsnav::app
