#pragma once
// Replay of a legacy folder (the report's layout, see legacy_folder.hpp) as a Source: channels
// acc_x_counts, acc_y_counts, gyro_z_counts; times from timing.txt. Built on io::LegacyFolderReader,
// so every check (numbers, integrality, 0 .. 2^bits - 1, strictly increasing times, equal lengths)
// raises InputError naming file, line and field.
#include <filesystem>
#include <memory>
#include <optional>

#include "memsnav/core/source.hpp"
#include "memsnav/io/legacy_folder.hpp"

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
  /// cal.txt of the folder when present and valid (the run calibrates itself; this is for reference).
  const std::optional<legacy::Bias>& cal_bias() const { return cal_; }

 private:
  LegacyFolderReader reader_;
  Layout layout_;
  RecordingInfo info_;
  std::optional<legacy::Bias> cal_;
  std::int64_t max_count_;
};

}  // namespace memsnav::io
