#pragma once
// Job `calib bias`: sensor biases from a still recording, one formula (mean and sample standard
// deviation over a window of still samples) for both kinds of input:
//  * a test-bed recording (the project's CSV or a legacy one-number-per-line file): the report's step
//    1 (5.2.1, 5.3), the gyro averaged over the first N frames and the accelerometers over the next N
//    (or all over the same N), in counts and volts; stored as method `bias-average`;
//  * an IMU recording (imu_tk, MPU6050, generic CSV): the gyro bias triad over the whole recording (or
//    its first N samples) with nominal scales, stored as a triad model (method `still-bias`) that
//    `calib apply` uses when the poses cannot determine a full multi-position model.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "memsnav/calib/basic.hpp"
#include "memsnav/calib/multi_position.hpp"

namespace memsnav::app {

struct BiasRequest {
  std::string file;
  std::string format = "auto";  ///< auto | testbed | imu_tk | mpu6050 | csv (auto: acc_cols -> csv, .mat -> imu_tk, acc_x_g -> mpu6050, else testbed)
  int points = 0;               ///< samples averaged per channel; 0 = testbed: its calibration_points, IMU: all
  // test-bed recordings
  std::string testbed = "testbed-2007";        ///< ADC and sensors
  std::string legacy_channel = "gyro_z_counts";  ///< channel name of a one-number-per-line file
  bool same_window = false;                    ///< all channels over the same first N frames
  // IMU recordings
  std::string gyro_file;          ///< imu_tk: the gyro .mat text beside `file` (the acc one)
  std::string t_col = "t_s";
  std::vector<std::string> acc_cols, gyro_cols;  ///< csv columns
  std::vector<double> acc_scale;   ///< nominal m/s^2 per raw unit, 1 or 3 values (default mpu6050 g, else 1)
  std::vector<double> gyro_scale;  ///< nominal rad/s per raw unit, 1 or 3 values (default mpu6050 -+pi/180, else 1)
  // storage
  std::string store;    ///< calibration store root; empty = do not store
  std::string serial;   ///< sensor serial, required with store
  std::string profile;  ///< IMU: profile name recorded with the calibration
};

struct BiasResult {
  std::string format;  ///< resolved format
  int points = 0;      ///< window length used (testbed) or samples averaged (IMU)
  // testbed
  struct Channel {
    calib::ChannelBias bias;
    std::string unit;    ///< the channel's unit suffix ("counts", "V", "mV")
    double std_V = 0.0;  ///< sample std in volts
  };
  std::vector<Channel> channels;
  bool same_window = false;
  // IMU
  std::size_t samples = 0;
  double duration_s = 0.0;                                  ///< s, first to last sample of the recording
  calib::TriadModel acc, gyro;                              ///< nominal scales, gyro bias in raw units
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();       ///< raw units, sample std
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero();       ///< raw units
  std::string calibration_id;                               ///< store id, empty when not stored
  bool imu() const { return format != "testbed"; }
};

/// RequestError: points < 0, serial missing with store, acc_scale/gyro_scale not 1 or 3 values, format.
BiasResult calib_bias(const BiasRequest& request);

}  // namespace memsnav::app
