#pragma once
// Job `calib multi-position`: the imu_tk method (9-parameter accelerometer, 12-parameter gyro) on one
// recording, or the accelerometer on the static poses of several recordings pooled; optional cross-check
// against imu_tk .calib files, imu_tk-format output, storage and figures.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/calib/multi_position.hpp"

namespace memsnav::app {

struct MultiPositionRequest {
  ImuInput input;
  std::vector<std::string> more;  ///< more recordings (same format) pooled for the accelerometer fit
  double g = 9.81744;             ///< m/s^2, local gravity
  double init_interval_s = 50.0, threshold_multiplier = 6.0, window_s = 1.0, min_static_s = 1.0, trim_s = 0.0;  ///< s, -, s, s, s
  std::size_t min_poses = 12;
  std::vector<double> acc_init_bias;    ///< raw units, 1 or 3 values (default imu_tk 32768, else mid-range)
  std::vector<double> acc_init_scale;   ///< m/s^2 per raw unit, 1 or 3 values
  std::vector<double> gyro_init_scale;  ///< rad/s per raw unit, 1 or 3 values (default by format)
  bool no_gyro = false, uniform_dt = false, actual_dt = false;
  std::string plot_dir, store, serial, profile, write_calib, compare_acc_calib, compare_gyro_calib;
  ProgressFn progress;
};

struct MultiPositionJobResult {
  calib::MultiPositionResult fit;
  calib::MultiPositionOptions options;
  nlohmann::json report;            ///< io::multi_position_json plus source, format, time base, cross-checks, id, figures
  std::string format;               ///< resolved input format
  double threshold_multiplier = 6.0;
  std::string calibration_id;       ///< empty when not stored
  std::vector<std::string> figures;
};

/// RequestError: acc_init_bias/acc_init_scale/gyro_init_scale not 1 or 3 values, serial missing with
/// store, input.format/acc_cols; InputError from the fit when the poses cannot determine the model.
MultiPositionJobResult calib_multi_position(const MultiPositionRequest& request);

}  // namespace memsnav::app
