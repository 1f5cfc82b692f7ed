#pragma once
// The `spec-check` job: datasheet compliance of measured values (docs/spec-check.md). The measurements
// come either from a YAML of already-measured voltages or from test-bed recordings: means with 95 %
// confidence, noise densities by Welch PSD with the test bed's RC filter divided out, tempcos by line
// fits against the gyro's TEMP channel. Which measurement comes from which file is decided here; each
// recording is opened once, whatever it is used for.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/clipping.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/speccheck/speccheck.hpp"

namespace memsnav::app {

/// A +1 g / -1 g recording and the accelerometer axis held along gravity.
struct OneGFile {
  enum class Axis { detect, x, y };
  Axis axis = Axis::detect;  ///< detect: the axis whose mean moved most from the 0 g recording
  std::filesystem::path file;
};
/// A recording on a rate table turning at a constant rate.
struct RateTableFile {
  double rate_dps = 0.0;  ///< deg/s, clockwise positive, non-zero
  std::filesystem::path file;
};
/// Self-test pin held low and high.
struct SelfTestFiles {
  std::string pin;  ///< "ST" (accelerometer), "ST1" or "ST2" (gyro)
  std::filesystem::path low, high;
};

struct SpecCheckRequest {
  /// Profiles (sensor or test bed, name in profiles/ or path), applied in order; they override the
  /// measurement file's profiles.
  std::vector<std::string> profiles;
  /// Measurements mode: a YAML of measured voltages (exclusive with `testbed`).
  std::filesystem::path measurements;
  /// Recordings mode: the test bed (ADC, sensors, filters) and its recordings (CSV with t_s and
  /// acc_x/acc_y/gyro_z[_temp] in _counts or _V).
  std::string testbed;
  std::filesystem::path zero_g;        ///< still, level: zero-g bias (and null/noise without `still`)
  std::vector<OneGFile> plus_g;        ///< axis held at +1 g
  std::vector<OneGFile> minus_g;       ///< axis held at -1 g
  std::filesystem::path still;         ///< still recording for the gyro null and the noise densities
  std::vector<RateTableFile> rate_table;
  std::vector<SelfTestFiles> self_test;
  std::filesystem::path temp_sweep;    ///< still over a temperature change, with gyro_temp
  std::optional<std::pair<double, double>> noise_band_hz;  ///< Hz, 0 <= F1 < F2; default 0.01..0.1 x rate
  std::optional<double> supply_V;      ///< V, > 0; default the test bed's supply
  /// Duplicated timestamps in the recordings (io::SourceOptions::time_policy): refuse (unset: the
  /// format's default), keep, nudge.
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  ProgressFn progress;                 ///< one line per recording measured
};

/// How many samples of one recording were clipped (ADC count at 0 or 2^bits - 1, or flagged saturated)
/// and where, over the test-bed channels read from it.
struct RecordingClips {
  std::string file;
  ClipSummary clipped;
};

struct SpecCheckResult {
  speccheck::SpecMeasurements measurements;
  std::vector<speccheck::CheckLine> lines;
  speccheck::Summary summary;
  std::string source;  ///< "recordings" or the measurement file's name
  /// Recordings mode: every recording read, in the order read, with its clipped samples (a clipped
  /// count is not a measurement: it enters the means and densities above). Empty for a measurements file.
  std::vector<RecordingClips> recordings;
};

/// RequestError naming the field (measurements, testbed, plus_g[i], minus_g, zero_g, still, rate_table[i],
/// self_test[i], noise_band_hz, supply_V) for a request that cannot be carried out; InputError for bad
/// files. An empty check list is an InputError (nothing to check).
SpecCheckResult spec_check(const SpecCheckRequest& request);

/// Measurements from test-bed recordings only (what spec_check does in recordings mode before evaluating).
/// `recordings`, when given, receives every recording read with its clipped samples.
speccheck::SpecMeasurements measure_from_recordings(const sensor::TestBedConfig& tb, const SpecCheckRequest& request,
                                                    std::vector<RecordingClips>* recordings = nullptr);

}  // namespace memsnav::app
