#pragma once
// Job `calib rate-table`: plateaus of one gyro recording on a rate table, each assigned its commanded
// rate (given, or from a nominal sensitivity and rate step), then sensitivity, bias, +- asymmetry,
// linearity and g-sensitivity (calib::fit_rate_table); optional figure.
#include <limits>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/calib/rate_table.hpp"

namespace memsnav::app {

struct RateTableRequest {
  std::string file;
  std::string col;                 ///< gyro output column (counts or V)
  std::string t_col = "t_s";       ///< time column, s
  std::string accel_col;           ///< specific force along the tilt, m/s^2 (g-sensitivity); empty = none
  std::vector<double> rates_dps;   ///< commanded rates in plateau order, deg/s
  double nominal_mV_per_dps = 0.0; ///< nominal sensitivity for rate assignment, mV/(deg/s)
  double rate_step_dps = 0.0;      ///< rate grid for nominal assignment, deg/s
  double zero_output_V = std::numeric_limits<double>::quiet_NaN();  ///< V, output nearest zero rate (default 2.5)
  double volts_per_count = 0.0;    ///< > 0: convert counts to V
  double fs_dps = 0.0;             ///< full scale for % FS, deg/s (0 = max |rate|)
  double window_s = 1.0, threshold_multiplier = 3.0, min_plateau_s = 3.0, trim_s = 0.5;  ///< s, -, s, s
  std::string plot_dir;            ///< write rate_table.png here
  ProgressFn progress;
};

struct RateTableJobResult {
  std::vector<calib::RatePlateau> plateaus;
  calib::RateTableResult fit;
  std::string unit;  ///< output unit ("V" or "<col> units")
  std::vector<std::string> figures;
};

/// RequestError("rates_dps") without rates or a nominal sensitivity and step; ("volts_per_count") for
/// nominal assignment on counts.
RateTableJobResult calib_rate_table(const RateTableRequest& request);

}  // namespace memsnav::app
