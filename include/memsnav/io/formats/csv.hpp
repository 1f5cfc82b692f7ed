#pragma once
// The "csv" format: the project's CSV recording (docs/recording-format.md) and any numeric table.
// A recording ('# memsnav-recording: 1' first) is read strictly: time column t_s, every channel
// named with a unit suffix, '# key: value' metadata (profile, rate_hz, device, adc_bits).
// Any other table (CSV ',' ';' tab, whitespace, one number per line; header or none; plain or .xz):
// time column from kTimeColumns (or SourceOptions::time_column), else times from a rate
// (SourceOptions::table_rate_hz or '# rate_hz:'); channel units from the names (unit_from_channel_name)
// or SourceOptions::column_units; columns with no unit are unitless. The reader streams in constant
// memory. Every defect is an InputError naming file, line and field.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/sink.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

/// Version written in "# memsnav-recording: N" and accepted by the reader.
inline constexpr int kRecordingFormatVersion = 1;

struct CsvRecordingOptions {
  /// ADC resolution for the counts range check (0 .. 2^bits - 1) of any table, given by the caller.
  /// The file's "# adc_bits:" line must agree when both are given (InputError otherwise).
  std::optional<int> adc_bits;
  /// Bits for the project's recordings ("# memsnav-recording:") only, e.g. the test bed's, when
  /// adc_bits is not given. When no bits are known (neither these nor the file's "# adc_bits:" line)
  /// only integrality of counts is checked.
  std::optional<int> recording_adc_bits;
  /// Table settings (time column, rate, column units, skip rows, time-axis policy, profile check).
  /// adc_bits of SourceOptions is ignored here (the field above is the one in force).
  SourceOptions table;
};

/// Replays a CSV recording or table as a Source. Checks, each an InputError naming file, line and field:
/// a time column (or a rate); times finite and strictly increasing (TimeAxisCheck); in a recording
/// every channel name ends in a known unit suffix; no duplicate column; at least one and at most
/// kMaxChannels channels; values finite (NaN/inf rejected) and plausible for their unit
/// (|value| <= unit_info(unit).max_abs, "value ... is not physical"); counts channels integer and within
/// 0 .. 2^bits - 1 when bits are known; metadata "memsnav-recording" (when present) equal to 1,
/// "rate_hz" a positive number, "adc_bits" an integer 1..31, "profile" a known profile
/// (check_profile). Counts at 0 or 2^bits - 1 set the frame's saturation bit (the ADC clipped).
class CsvRecordingSource : public Source {
 public:
  explicit CsvRecordingSource(const std::filesystem::path& path, CsvRecordingOptions options = {});
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override;
  SourcePosition position() const override;
  std::size_t position_line() const override { return line_; }
  const TimeAxisCheck* time_axis() const override { return &time_; }
  /// ADC bits in force for the range check (nullopt when unknown).
  std::optional<int> adc_bits() const { return bits_; }
  /// Rows returned so far.
  std::size_t rows() const { return rows_; }
  /// True when the file declares itself a memsnav recording ('# memsnav-recording:').
  bool is_recording() const { return recording_; }

 private:
  void read_metadata(const SourceOptions& o);
  void read_header(const SourceOptions& o);
  void read_mapped_header(const SourceOptions& o, const std::vector<std::string>& cols, std::size_t header_line);
  void time_from_rate(const SourceOptions& o, std::size_t header_line);
  [[noreturn]] void not_physical(std::size_t c, double v) const;
  TableReader table_;
  Layout layout_;
  RecordingInfo info_;
  std::optional<int> bits_;
  std::optional<int> recording_bits_;
  bool recording_ = false;
  std::optional<TimeColumn> t_col_;
  double dt_ns_ = 0.0;  // interval when times come from a rate
  std::vector<std::size_t> ch_col_;  // table column of each channel
  std::vector<double> max_abs_;      // unit_info(unit).max_abs of each channel
  std::vector<double> sign_;         // per channel +-1 under a channel map (empty: none)
  std::vector<double> row_;
  TimeAxisCheck time_;
  std::size_t rows_ = 0;
  std::size_t line_ = 0;
  const Frame* zeroed_ = nullptr;  // frame whose values past the layout were zeroed
};

/// Streams Frames into a CSV recording; the file appears under its name only on close() (atomic).
/// Destruction without close() leaves nothing behind. A RecordingSink.
class CsvRecordingWriter : public RecordingSink {
 public:
  /// A sink to be open()ed later. adc_bits, when given, is written as "# adc_bits:" and counts are
  /// checked against it on write.
  explicit CsvRecordingWriter(const std::filesystem::path& path, std::optional<int> adc_bits = std::nullopt);
  /// Create and open at once. layout: channel names must carry a unit suffix (std::invalid_argument
  /// otherwise).
  CsvRecordingWriter(const std::filesystem::path& path, const Layout& layout, const RecordingInfo& info,
                     std::optional<int> adc_bits = std::nullopt);
  void open(const Layout& layout, const RecordingInfo& info) override;
  /// Append one row. std::invalid_argument when t_ns does not increase, a value is not finite, or a
  /// counts value is not an integer in range (the file would not read back).
  void write(const Frame& f) override;
  /// Flush, fsync and rename into place. std::invalid_argument when no row was written.
  void close() override;
  void abort() override;
  std::size_t frames() const override { return rows_; }
  std::filesystem::path path() const override { return path_; }
  std::size_t rows() const { return rows_; }

 private:
  std::filesystem::path path_;
  std::optional<AtomicFile> file_;
  Layout layout_;
  std::optional<int> bits_;
  std::optional<std::int64_t> prev_t_ns_;
  std::size_t rows_ = 0;
  std::string line_;
  bool closed_ = false;
};

/// Column names of the MPU6050 CSV (sunsided/sensor-fusion set 2), in file order.
inline constexpr const char* kMpu6050Columns[] = {"sec",        "acc_x_g",    "acc_y_g",    "acc_z_g",
                                                  "gyro_x_dps", "gyro_y_dps", "gyro_z_dps", "temp_C"};
/// True when a header is the MPU6050 layout (bare-path auto-detection).
bool is_mpu6050_header(const std::vector<std::string>& columns);
/// "mpu6050:FILE": the csv reader, refusing files whose header is not kMpu6050Columns.
std::unique_ptr<Source> open_mpu6050(const std::filesystem::path& path, const SourceOptions& options);

}  // namespace memsnav::io
