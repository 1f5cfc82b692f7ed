#pragma once
// Job `calib thermal`: bias (and sensitivity) vs temperature. Two modes:
//  * one temperature-swept recording: a polynomial in temperature fitted to every sample
//    (calib::fit_thermal), the sensitivity too when an applied input varies;
//  * pooled static intervals of several recordings (or `pooled` for one): the static intervals of every
//    file, detected with one threshold for all of them, give (temperature, mean output) points fitted by
//    calib::fit_thermal_points, which says when the span cannot determine a coefficient.
// Temperature from the sensor's own output (profile temperature_sensor: V or counts), degC or K.
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/calib/thermal.hpp"

namespace memsnav::app {

struct ThermalRequest {
  std::vector<std::string> files;
  std::vector<std::string> cols;       ///< output columns (sweep mode: exactly one)
  std::string temp_col;                ///< temperature column
  std::string temp_unit = "V";         ///< V | counts (through profile's temperature_sensor) | degC | K
  std::string profile = "adxrs150";    ///< profile with temperature_sensor, for V/counts
  double volts_per_count = 5.0 / 1023.0;  ///< V per count for temp_unit counts
  double output_scale = 1.0;           ///< multiplies the output column
  std::string input_col;               ///< applied input (sweep mode), for the sensitivity fit
  std::string input_unit = "dps";      ///< dps | radps
  int order = 2, sf_order = 1;         ///< bias / sensitivity polynomial orders
  double min_span_K = 5.0;             ///< K
  std::size_t decimate = 1;            ///< sweep mode: every N-th sample
  bool pooled = false;                 ///< pooled mode also for one file
  std::vector<std::string> detect_cols;  ///< pooled: 1-3 columns for static detection (default cols)
  std::string t_col;                   ///< pooled: time column (default t_s, or sec without t_s)
  double threshold_multiplier = 6.0, window_s = 1.0, min_static_s = 5.0, trim_s = 0.5;  ///< -, s, s, s
  double quiet_percentile = 10.0, segment_s = 0.0;  ///< %, s
  std::string plot_dir;
  ProgressFn progress;
};

struct ThermalSweepResult {
  calib::ThermalFit fit;
  std::size_t samples = 0;
};

struct ThermalPooledColumn {
  std::string name;
  std::vector<calib::ThermalPoint> points;
  calib::ThermalPointFit fit;
};

struct ThermalJobResult {
  std::optional<ThermalSweepResult> sweep;   ///< sweep mode
  std::vector<ThermalPooledColumn> columns;  ///< pooled mode, per output column
  std::vector<std::string> files_without_static_interval;
  bool all_determined = true;                ///< pooled: every column's coefficient determined
  std::vector<std::string> figures;
  bool pooled() const { return !sweep; }
};

/// RequestError: temp_unit, input_col in pooled mode, cols / detect_cols counts.
ThermalJobResult calib_thermal(const ThermalRequest& request);

}  // namespace memsnav::app
