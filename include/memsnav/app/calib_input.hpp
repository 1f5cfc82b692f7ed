#pragma once
// Reading the recordings the calibration jobs take, in one place: the IMU formats (imu_tk .mat text,
// the MPU6050 CSV, a generic CSV with named columns) and the test bed's own recordings (the project's
// CSV with unit-suffixed channels, or a legacy file with one number per line). Request errors name the
// request fields of ImuInput ("format", "acc_cols"); bad data in files stays an InputError.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/calib/basic.hpp"
#include "memsnav/core/sample.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/channels.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::app {

/// Which IMU recording and how to read it.
struct ImuInput {
  std::string file;                    ///< accelerometer (or combined) recording
  std::string gyro_file;               ///< imu_tk gyro .mat text (same timestamps); may be empty
  std::string format = "auto";         ///< imu_tk | mpu6050 | csv | auto (.mat -> imu_tk, acc_x_g column -> mpu6050)
  std::string t_col = "t_s";           ///< csv: time column, s
  std::vector<std::string> acc_cols;   ///< csv: accelerometer columns x,y,z
  std::vector<std::string> gyro_cols;  ///< csv: gyro columns x,y,z (or none)
};

/// The format `auto` resolves to for `file` (imu_tk, mpu6050 or csv); other values are returned as given.
std::string resolve_imu_format(const std::string& format, const std::string& file);

/// True when `path` is a folder (a legacy folder) or, not naming an existing file, starts with a
/// registered source scheme ("sim:", "legacy:", "csv:", ...): it is opened with io::open_source as is.
bool is_source_spec(const std::string& path);

/// True when the table `file` has the MPU6050's acc_x_g column (format auto).
bool is_mpu6050_file(const std::string& file);

/// Chosen channels of a table through the one reading path (io::read_channels on "csv:FILE"), values as
/// recorded: time from `time_column` ("" = the first of kTimeColumns present; "none" = from rate_hz) or,
/// without a time column, from rate_hz (Hz). Counts are not range-checked (the job knows its ADC);
/// InputError for bad data, unknown channels and a missing time column without a rate.
io::ChannelData read_table_channels(const std::string& file, const std::vector<std::string>& channels,
                                    const std::string& time_column, std::optional<double> rate_hz = std::nullopt);

/// Reads `in` in its (resolved) format. RequestError("acc_cols") for csv without columns,
/// RequestError("format") for an unknown format.
io::ImuRecording read_imu(const ImuInput& in);

/// A test-bed recording in memory, read through the one reading path (io::read_channels): the
/// project's CSV (t_s + unit-suffixed channels, '#' metadata), any table the csv source reads, or a
/// legacy file with one number per line (one channel named `legacy_channel`, counts, timed by the test
/// bed's sample interval). Counts are checked against the test bed's ADC and flagged saturated at the
/// ADC rails and at the sensor's output swing (acc_* / gyro_* channels, the profile's swing).
struct ChannelRecording {
  std::string file;
  Layout layout;
  std::vector<Frame> frames;
};
ChannelRecording read_channel_recording(const std::string& path, const sensor::TestBedConfig& tb,
                                        const std::string& legacy_channel);

/// Mean of one channel (volts in mean_V) over the first `points` frames (0 = all); InputError when the
/// channel is missing, not a voltage, or the recording is shorter.
calib::ChannelBias channel_mean(const ChannelRecording& rec, const std::string& channel, int points,
                                const sensor::AdcConfig& adc);

/// Mean of the measured supply (channel supply_V) over the first `points` frames (0 = all), V; NaN
/// when the recording has no supply_V channel.
double mean_supply_V(const ChannelRecording& rec, int points);

/// Nominal rad/s per raw unit of the MPU6050 gyro (deg/s, X sign flipped: SOURCE.txt), from the unit
/// table (nav::to_si).
Eigen::Vector3d mpu6050_gyro_scale();

/// "gyro_z_counts" -> "gyro_z": the channel without its unit suffix, as used in record parameter names.
std::string axis_of(const std::string& channel);

/// One value for all three axes ({v}) or one per axis ({x, y, z}), in the request's unit; any other
/// count is a RequestError naming `field`.
Eigen::Vector3d per_axis(const std::vector<double>& v, const char* field);

}  // namespace memsnav::app
