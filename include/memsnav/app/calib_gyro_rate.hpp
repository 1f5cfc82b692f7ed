#pragma once
// Job `calib gyro-rate` (report 6.7.5): gyro sensitivity S = (V_rot - V_still) / rate from a still
// recording and one at a known table rate, each averaged whole (or its first N samples), in volts
// through the test bed's ADC, checked against the data sheet and storable (method gyro-rate). A rate
// table with plateaus in one recording is `calib rate-table`.
#include <string>

namespace memsnav::app {

struct GyroRateRequest {
  std::string still, rotating;           ///< recordings at rest and at the table rate
  std::string channel = "gyro_z_counts";
  double rate_dps = 0.0;                 ///< table rate, deg/s (clockwise positive; Table 13 used -2)
  int points = 0;                        ///< average only the first N samples of each (0 = all)
  std::string testbed = "testbed-2007";
  std::string store, serial;
};

struct GyroRateResult {
  std::string channel;
  double v_still_V = 0.0, v_rotating_V = 0.0, rate_dps = 0.0;
  double sensitivity_V_per_radps = 0.0, sensitivity_mV_per_dps = 0.0;
  bool within_datasheet = false;
  double datasheet_min_mV_per_dps = 0.0, datasheet_max_mV_per_dps = 0.0;
  std::string calibration_id;
};

/// RequestError("rate_dps") for a zero or non-finite rate, ("serial") when storing without one.
GyroRateResult calib_gyro_rate(const GyroRateRequest& request);

}  // namespace memsnav::app
