#pragma once
// The project's CSV recording format (docs/recording-format.md): '#'-prefixed metadata lines
// ("# memsnav-recording: 1", "# profile: testbed-2007", "# rate_hz: 6.06", "# device: ...",
// "# adc_bits: 10", free "# key: value"), a header whose first column is t_s (seconds) and whose other
// columns are channels named with a unit suffix (acc_x_counts, gyro_z_dps, supply_V, ...), then one row
// per sample. Plain or xz-compressed (".xz"). The reader streams in constant memory.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::io {

/// Version written in "# memsnav-recording: N" and accepted by the reader.
inline constexpr int kRecordingFormatVersion = 1;

struct CsvRecordingOptions {
  /// ADC resolution for the counts range check (0 .. 2^bits - 1), e.g. from the test bed. The file's
  /// "# adc_bits:" line must agree when both are given (InputError otherwise); when neither is given
  /// only integrality of counts is checked.
  std::optional<int> adc_bits;
};

/// Replays a CSV recording as a Source. Checks, each an InputError naming file, line and field:
/// t_s column present; times finite and strictly increasing (duplicates and decreases named as such);
/// every channel name ends in a known unit suffix; no duplicate column; at most kMaxChannels channels;
/// values finite (NaN/inf rejected); counts channels integer and within 0 .. 2^bits - 1 when bits are
/// known; metadata "memsnav-recording" (when present) equal to 1, "rate_hz" a positive number,
/// "adc_bits" an integer 1..31. Counts at 0 or 2^bits - 1 set the frame's saturation bit (the ADC clipped).
class CsvRecordingSource : public Source {
 public:
  explicit CsvRecordingSource(const std::filesystem::path& path, CsvRecordingOptions options = {});
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override;
  /// ADC bits in force for the range check (nullopt when unknown).
  std::optional<int> adc_bits() const { return bits_; }
  /// Rows returned so far.
  std::size_t rows() const { return rows_; }

 private:
  TableReader table_;
  Layout layout_;
  RecordingInfo info_;
  std::optional<int> bits_;
  std::size_t t_col_ = 0;
  std::vector<std::size_t> ch_col_;  // table column of each channel
  std::vector<double> row_;
  std::optional<std::int64_t> prev_t_ns_;
  std::size_t prev_line_ = 0;
  std::size_t rows_ = 0;
};

/// Streams Frames into a CSV recording; the file appears under its name only on close() (atomic).
/// Destruction without close() leaves nothing behind.
class CsvRecordingWriter {
 public:
  /// layout: channel names must carry a unit suffix (std::invalid_argument otherwise). adc_bits, when
  /// given, is written as "# adc_bits:" and counts are checked against it on write.
  CsvRecordingWriter(const std::filesystem::path& path, const Layout& layout, const RecordingInfo& info,
                     std::optional<int> adc_bits = std::nullopt);
  /// Append one row. std::invalid_argument when t_ns does not increase, a value is not finite, or a
  /// counts value is not an integer in range (the file would not read back).
  void write(const Frame& f);
  /// Flush, fsync and rename into place. std::invalid_argument when no row was written.
  void close();
  std::size_t rows() const { return rows_; }
  const std::filesystem::path& path() const { return file_.path(); }

 private:
  AtomicFile file_;
  Layout layout_;
  std::optional<int> bits_;
  std::optional<std::int64_t> prev_t_ns_;
  std::size_t rows_ = 0;
  std::string line_;
  bool closed_ = false;
};

}  // namespace memsnav::io
