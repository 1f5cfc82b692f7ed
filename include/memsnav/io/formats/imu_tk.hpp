#pragma once
// The "imu_tk" format: imu_tk's text pair (".mat" despite the name), 4 whitespace-separated columns
// t (s), x, y, z raw counts per line, one file for the accelerometer and one for the gyro with the
// same timestamps. Spec: "imu_tk:ACC.mat,GYRO.mat", "imu_tk:ACC.mat" (accelerometer only) or
// "imu_tk:,GYRO.mat". Channels acc_x_counts .. acc_z_counts, gyro_x_counts .. gyro_z_counts (16-bit
// counts, offset about 32768).
#include <filesystem>
#include <memory>
#include <optional>

#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

class ImuTkSource : public Source {
 public:
  /// Either path may be empty (not both). InputError when a file is missing, has not 4 columns, or
  /// when the gyro file's times differ from the accelerometer's (by more than 1 us) or it ends early.
  ImuTkSource(const std::filesystem::path& acc, const std::filesystem::path& gyro, const SourceOptions& options = {});
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override;
  SourcePosition position() const override;
  std::size_t position_line() const override { return line_; }
  const TimeAxisCheck* time_axis() const override { return &time_; }

 private:
  std::optional<TableReader> acc_, gyro_;
  Layout layout_;
  RecordingInfo info_;
  std::vector<double> ra_, rg_;
  TimeAxisCheck time_;
  std::optional<int> bits_;  // SourceOptions::table_adc_bits: range-check counts against this ADC
  void check_counts(Frame& f, std::size_t n, bool acc_row) const;
  std::string first_file_;
  std::size_t line_ = 0;
};

/// Parse "ACC[,GYRO]" into the two paths (either may be empty). InputError naming the spec when both are.
std::pair<std::filesystem::path, std::filesystem::path> parse_imu_tk_spec(const std::string& rest);

}  // namespace memsnav::io
