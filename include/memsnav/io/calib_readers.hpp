#pragma once
// Readers for the recordings the multi-position / thermal calibrations use: imu_tk's whitespace
// ".mat" text pair (timestamp s, x, y, z raw counts), the MPU6050 CSV of sunsided/sensor-fusion
// (sec, acc_*_g, gyro_*_dps, temp_C) and a generic CSV with named columns. Values are returned as
// recorded ("raw": counts, or g / dps for the MPU6050); the calibration maps them to SI.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/calib/multi_position.hpp"

namespace memsnav::io {

struct ImuRecording {
  std::string name;                    ///< source file(s), for messages and metadata
  std::vector<double> t_s;             ///< s, strictly increasing
  std::vector<Eigen::Vector3d> acc;    ///< raw accelerometer (counts, or g for the MPU6050)
  std::vector<Eigen::Vector3d> gyro;   ///< raw gyro (counts, or dps for the MPU6050); empty if none
  std::vector<double> temp_degC;       ///< degC per sample; empty if none
  std::vector<std::size_t> line;       ///< 1-based source line of each sample (first file)
};

/// imu_tk pair: acc and gyro files with identical timestamps (checked). Either path may be empty.
ImuRecording read_imu_tk(const std::filesystem::path& acc_path, const std::filesystem::path& gyro_path);
/// MPU6050 CSV (sec, acc_x_g ..., gyro_x_dps ..., temp_C).
ImuRecording read_mpu6050(const std::filesystem::path& path);
/// Generic CSV: time column (s) and column names for acc (3), gyro (0 or 3), temperature (optional, degC).
ImuRecording read_imu_csv(const std::filesystem::path& path, const std::string& t_col,
                          const std::vector<std::string>& acc_cols, const std::vector<std::string>& gyro_cols,
                          const std::string& temp_col = "");

/// Timestamps that strictly increase are required by the calibrations; this throws InputError naming
/// the file and line of the first non-increasing one.
void check_increasing(const ImuRecording& rec);
/// Replace t_s by t0 + i * mean dt (for bursty timestamps, e.g. the MPU6050: dt 0.002 then 0.03 s).
void make_uniform_time(ImuRecording& rec);

/// imu_tk ".calib" text: 3x3 misalignment T, 3x3 scale K (diagonal), 3x1 bias b (27+... numbers in
/// that order, blank lines ignored); calibrated = T K (raw - b).
calib::TriadModel read_imu_tk_calib(const std::filesystem::path& path);
/// Write the same format (atomically).
void write_imu_tk_calib(const std::filesystem::path& path, const calib::TriadModel& m);

}  // namespace memsnav::io
