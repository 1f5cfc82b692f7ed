#pragma once
// The report's recording layout ("legacy folder"): one number per line in
//   timing.txt   sample times, s (strictly increasing)
//   accelx.txt   raw ADC counts of the accelerometer X axis (integers 0 .. 2^bits - 1)
//   accely.txt   raw ADC counts of the accelerometer Y axis
//   gyro.txt     raw ADC counts of the yaw gyro
//   cal.txt      three lines: bias of accel X, accel Y, gyro, V (optional: --calibrate-first)
// and the pipeline's outputs (docs/pipeline.md): accelxcal/accelycal/gyrocal.txt (V, one per sample),
// positionx/positiony.txt (m, one per interval), positiong.txt (deg, per interval),
// xposition/yposition.txt (m, per interval).
// Readers stream in constant memory and raise memsnav::InputError naming file, line and field for every
// defect; writers write to temporaries and rename only when everything succeeded.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "memsnav/core/clipping.hpp"
#include "memsnav/core/sample.hpp"
#include "memsnav/legacy/pipeline.hpp"

namespace memsnav::io {

/// File names of the layout.
namespace legacy_files {
inline constexpr const char* kTiming = "timing.txt";
inline constexpr const char* kAccelX = "accelx.txt";
inline constexpr const char* kAccelY = "accely.txt";
inline constexpr const char* kGyro = "gyro.txt";
inline constexpr const char* kCal = "cal.txt";
inline constexpr const char* kAccelXCal = "accelxcal.txt";
inline constexpr const char* kAccelYCal = "accelycal.txt";
inline constexpr const char* kGyroCal = "gyrocal.txt";
inline constexpr const char* kPositionX = "positionx.txt";
inline constexpr const char* kPositionY = "positiony.txt";
inline constexpr const char* kPositionG = "positiong.txt";
inline constexpr const char* kXPosition = "xposition.txt";
inline constexpr const char* kYPosition = "yposition.txt";
/// The eight outputs of process_legacy_folder, in the order they are renamed into place.
inline constexpr const char* kOutputs[] = {kAccelXCal, kAccelYCal, kGyroCal, kPositionX,
                                           kPositionY, kPositionG, kXPosition, kYPosition};
}  // namespace legacy_files

/// One sample of a legacy folder: time (ns) and raw counts.
struct LegacySample {
  std::int64_t t_ns = 0;
  std::int64_t acc_x_counts = 0;
  std::int64_t acc_y_counts = 0;
  std::int64_t gyro_counts = 0;
  std::uint32_t saturated = 0;  ///< bit 0 acc x, 1 acc y, 2 gyro: count at 0 or 2^bits - 1 (clipped)
};

/// Streams timing/accelx/accely/gyro.txt in lock step (plain text; "<name>.xz" is read when the plain
/// file is absent). Checks: malformed/NaN/inf numbers, non-integer counts, counts outside
/// 0 .. 2^adc_bits - 1, times not strictly increasing (TimeAxisCheck: duplicates reported as such), files of different
/// lengths, empty files. Field names in errors: t_s, acc_x_counts, acc_y_counts, gyro_z_counts.
class LegacyFolderReader {
 public:
  LegacyFolderReader(const std::filesystem::path& dir, int adc_bits = 10);
  ~LegacyFolderReader();
  LegacyFolderReader(const LegacyFolderReader&) = delete;
  LegacyFolderReader& operator=(const LegacyFolderReader&) = delete;

  /// Next sample; false at the (common) end of all four files. Throws InputError.
  bool next(LegacySample& s);
  /// Samples returned so far.
  std::size_t samples() const { return n_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::size_t n_ = 0;
};

/// Read cal.txt: exactly three finite numbers (V), each within 0 .. vref_V (a value outside is almost
/// surely counts written instead of volts). Throws InputError (file, line, field acc_x_bias_V /
/// acc_y_bias_V / gyro_bias_V), also when the file is missing.
legacy::Bias read_cal_file(const std::filesystem::path& path, double vref_V = 5.0);
/// Write cal.txt atomically (shortest round-trip decimal, V).
void write_cal_file(const std::filesystem::path& path, const legacy::Bias& bias);

/// Format helpers shared by the writers (exact, round-trip): t_ns as decimal seconds ("0.165");
/// a double in shortest round-trip form. Return the number of chars written into buf (>= 32 chars).
std::size_t format_seconds(std::int64_t t_ns, char* buf);
std::size_t format_double(double v, char* buf);

/// Writes a recording in the legacy layout, streaming sample by sample (simulator, `memsnav run`).
/// Files are written under temporary names; close() renames them into place (cal.txt too when
/// set_bias() was called). Destruction without close() removes the temporaries.
class LegacyFolderWriter {
 public:
  /// Creates `dir` (and parents) if needed. adc_bits: counts must lie in 0 .. 2^bits - 1.
  explicit LegacyFolderWriter(const std::filesystem::path& dir, int adc_bits = 10);
  ~LegacyFolderWriter();
  LegacyFolderWriter(const LegacyFolderWriter&) = delete;
  LegacyFolderWriter& operator=(const LegacyFolderWriter&) = delete;

  /// Append one sample: time (ns, strictly increasing) and raw counts. std::invalid_argument when the
  /// time does not increase or a count is out of range (the file would not read back).
  void push(std::int64_t t_ns, std::int64_t acc_x_counts, std::int64_t acc_y_counts, std::int64_t gyro_counts);
  void push(const LegacySample& s) { push(s.t_ns, s.acc_x_counts, s.acc_y_counts, s.gyro_counts); }
  /// Also write cal.txt with this bias (V) on close().
  void set_bias(const legacy::Bias& bias);
  /// Flush and rename everything into place. std::invalid_argument when no sample was pushed.
  void close();
  std::size_t samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Options of process_legacy_folder (`memsnav process`).
struct LegacyProcessOptions {
  legacy::Params params;             ///< conversion constants and threshold
  std::optional<legacy::Bias> bias;  ///< use this bias instead of cal.txt
  std::size_t calibrate_first = 0;   ///< > 0: bias = mean of the first N samples (cal.txt ignored)
  bool write_intermediates = true;   ///< write the eight output files
};

/// Where the bias of a run came from (for the terminal output).
enum class BiasSource { given, cal_file, first_samples };

/// The bias a run of the pipeline uses: options.bias, else the mean volts of the first
/// options.calibrate_first samples, else cal.txt of in_dir (InputError when missing or malformed).
legacy::Bias resolve_bias(const std::filesystem::path& in_dir, const LegacyProcessOptions& options,
                          BiasSource* source = nullptr);

/// Run the five-step pipeline on the legacy folder `in_dir`, writing the eight intermediate files into
/// `out_dir` (created if needed; may equal in_dir). Streams: memory is constant in the number of
/// samples. Needs at least 2 samples. The new set is written beside the old (temporaries) and renamed
/// only on success: on any error the temporaries are removed, an earlier run's outputs are kept, and
/// the error is rethrown (InputError for bad input). `bias_used`/`source` report the bias, `clipped`
/// the samples whose count sat at 0 or 2^bits - 1 (channels acc_x_counts, acc_y_counts, gyro_z_counts).
legacy::Result process_legacy_folder(const std::filesystem::path& in_dir, const std::filesystem::path& out_dir,
                                     const LegacyProcessOptions& options, legacy::Bias* bias_used = nullptr,
                                     BiasSource* source = nullptr, ClipSummary* clipped = nullptr);

/// The three channels of a legacy folder as a layout (acc_x_counts, acc_y_counts, gyro_z_counts).
const Layout& legacy_layout();

}  // namespace memsnav::io
