#pragma once
// The "legacy" format: the report's folder (see legacy_folder.hpp) as a Source, and as a RecordingSink.
// Channels acc_x_counts, acc_y_counts, gyro_z_counts; times from timing.txt. The reader is built on
// io::LegacyFolderReader, so every check (numbers, integrality, 0 .. 2^bits - 1, strictly increasing
// times, equal lengths) raises InputError naming file, line and field.
#include <filesystem>
#include <memory>
#include <optional>

#include "memsnav/core/source.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/sink.hpp"

namespace memsnav::io {

class LegacyFolderSource : public Source {
 public:
  /// dir: the folder; adc_bits: range of the counts (0 .. 2^bits - 1). Throws InputError when the
  /// folder or one of the four files is missing.
  explicit LegacyFolderSource(const std::filesystem::path& dir, int adc_bits = 10);
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  /// Counts at 0 or 2^bits - 1 set the frame's saturation bit.
  bool next(Frame& out) override;
  /// {dir/timing.txt, line of the last sample} (the four files share line numbers).
  SourcePosition position() const override;
  std::size_t position_line() const override { return reader_.samples(); }
  /// cal.txt of the folder when present and valid (the run calibrates itself; this is for reference).
  const std::optional<legacy::Bias>& cal_bias() const { return cal_; }

 private:
  LegacyFolderReader reader_;
  Layout layout_;
  RecordingInfo info_;
  std::optional<legacy::Bias> cal_;
  std::string timing_file_;
};

/// Writes frames as a legacy folder (timing.txt, accelx.txt, accely.txt, gyro.txt) through
/// LegacyFolderWriter: the layout must have acc_x_counts, acc_y_counts and gyro_z_counts (other
/// channels are not written). close() renames the files into place.
class LegacyFolderSink : public RecordingSink {
 public:
  explicit LegacyFolderSink(const std::filesystem::path& dir, int adc_bits = 10);
  ~LegacyFolderSink() override;
  void open(const Layout& layout, const RecordingInfo& info) override;
  void write(const Frame& frame) override;
  void close() override;
  void abort() override;
  std::size_t frames() const override;
  std::filesystem::path path() const override { return dir_; }
  /// The underlying writer (e.g. set_bias() before close()); valid after open().
  LegacyFolderWriter& writer();

 private:
  std::filesystem::path dir_;
  int bits_;
  std::unique_ptr<LegacyFolderWriter> w_;
  std::size_t ix_ = 0, iy_ = 0, ig_ = 0;
};

}  // namespace memsnav::io
