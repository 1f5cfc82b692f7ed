#pragma once
// Job `calib tumble`: the +-1 g tumble (report 5.2.1 / 6.7.3) and the six-position fit, one formula
// (calib::tumble_axis) for three ways in:
//  * readings: the mean outputs with each axis at +1 g and -1 g (1-3 axes), optionally at 0 g;
//  * one recording per pose of one channel (plus_file / minus_file), each averaged whole (or its
//    first N samples), in volts through the test bed's ADC, with the data-sheet check, the ratiometric
//    supply correction when the recordings carry supply_V, and the result storable (method tumble-1g);
//  * recordings whose static intervals are detected and assigned to poses (calib::tumble_from_recordings):
//    1-3 axes, per-pose standard errors, tilt correction, six-position cross-axis, optional figure.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::app {

struct TumbleRequest {
  // readings (output units)
  std::vector<double> plus, minus, zero;
  std::string unit;  ///< unit of readings/recordings, for reports (default V for readings; counts, g or units)
  // one recording per pose
  std::string plus_file, minus_file;
  std::string channel = "acc_x_counts";  ///< channel of plus_file/minus_file
  int points = 0;                        ///< average only the first N samples of each (0 = all)
  std::string testbed = "testbed-2007";  ///< ADC and data-sheet ranges for plus_file/minus_file
  std::string store, serial;             ///< save the plus_file/minus_file result
  // recordings with static intervals
  std::vector<std::string> positions;    ///< "FILE=POSE"
  std::vector<std::string> recordings;   ///< poses from the dominant axis
  int axes = 0;                          ///< 1-3; 0 = number of acc_cols, else 3
  std::string format = "auto";           ///< auto | mpu6050 | csv | imu_tk
  std::vector<std::string> acc_cols;     ///< csv columns x[,y[,z]]
  std::string t_col = "t_s";
  std::string duplicates = "error";      ///< error | merge | longest | aligned
  std::string reference = "quietest";    ///< quietest | initial
  double threshold_multiplier = 6.0, window_s = 1.0, min_static_s = 2.0, trim_s = 0.5;
  double init_interval_s = 10.0, quiet_percentile = 10.0, max_tilt_deg = 25.0;  ///< s, %, deg
  std::vector<double> nominal_bias, nominal_scale_per_g;  ///< 1 or 3 values, output units (per g)
  double g = units::kStandardGravity;    ///< m/s^2, for the m/s^2-per-unit equivalent of SF
  bool partial = false;
  std::string plot_dir;                  ///< write tumble_intervals.png here
  ProgressFn progress;
};

struct TumbleReadingsResult {
  std::vector<calib::TumbleAxis> axis;  ///< zero_g_mismatch set when zero readings were given
  std::string unit;
};

struct TumbleFilesResult {
  std::string channel;
  double v_plus_g_V = 0.0, v_minus_g_V = 0.0;  ///< V, the two means
  calib::TumbleAxis axis;                      ///< scale_per_g in V/g, bias in V (at the nominal supply when corrected)
  bool sf_within_datasheet = false, bias_within_datasheet = false;
  double sf_min_V_per_g = 0.0, sf_max_V_per_g = 0.0, bias_min_V = 0.0, bias_max_V = 0.0;  ///< data-sheet ranges
  double supply_measured_V;                    ///< V, NaN without a supply_V channel
  double supply_reference_V = 0.0;             ///< V, the profile's nominal supply
  std::string calibration_id;
};

struct TumbleRecordingsResult {
  calib::TumbleResult fit;
  std::string unit;
  int axes = 3;
  double g = units::kStandardGravity;
  double max_tilt_deg = 0.0;           ///< deg, largest pose tilt off its axis
  std::vector<std::string> figures;
};

struct TumbleJobResult {
  std::optional<TumbleReadingsResult> readings;
  std::optional<TumbleFilesResult> files;
  std::optional<TumbleRecordingsResult> recordings;
};

/// RequestError names the field: plus/minus/zero sizes, axes, duplicates, reference, format, acc_cols,
/// positions, nominal_*, serial; plus_file/minus_file cannot be combined with the other ways in.
TumbleJobResult calib_tumble(const TumbleRequest& request);

}  // namespace memsnav::app
