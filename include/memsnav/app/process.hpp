#pragma once
// The `process` job: a navigator over a recording in the report's legacy layout (timing.txt, accelx.txt,
// accely.txt, gyro.txt, cal.txt; docs/pipeline.md). method "legacy" is the report's five-step pipeline
// (io::process_legacy_folder: the eight intermediate files, numbers unchanged); any other navigator
// (nav::navigator_names()) converts each sample through the conversion stage and writes its track as
// trajectory.csv (t_s,x_m,y_m,z_m,yaw_deg). Any other source spec (a CSV recording or table, sim:...) runs
// the navigator over its frames through the conversion stage, the bias the mean of the first
// calibrate_first (default 50) samples unless given; outputs need `out` (RequestError("out")).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/clipping.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/legacy/pipeline.hpp"

namespace memsnav::app {

struct ProcessRequest {
  std::filesystem::path dir;                 ///< legacy folder to read, or an io::open_source spec (csv:FILE,
                                             ///< FILE, mpu6050:FILE, sim:...): every navigator, "legacy" too,
                                             ///< then runs through the conversion stage and writes trajectory.csv
  std::optional<std::filesystem::path> out;  ///< write outputs here instead of dir (created if needed)
  std::string method = "legacy";             ///< navigator name
  std::string testbed;                       ///< test-bed profile for ADC and sensitivities; empty = report defaults
  std::optional<int> adc_bits;               ///< overrides (bits; V; V/g; V/(deg/s)) of the test bed / defaults
  std::optional<double> vref_V;
  std::optional<double> acc_sf_V_per_g;
  std::optional<double> gyro_sf_V_per_dps;
  double threshold_mps2 = 0.0;               ///< legacy: |a| below this is zeroed, m/s^2; 0 = off
  std::size_t calibrate_first = 0;           ///< > 0: bias = mean of the first N samples instead of cal.txt
  std::optional<legacy::Bias> bias;          ///< use this bias (V) instead of cal.txt
  bool write_outputs = true;                 ///< legacy: the eight intermediate files; others: trajectory.csv
  /// Duplicated timestamps of a recording that is not a legacy folder (io::SourceOptions::time_policy):
  /// refuse (unset: the format's default), keep, nudge. A legacy folder's timing.txt has its own check.
  std::optional<TimeAxisOptions::Duplicates> time_policy;
};

struct ProcessResult {
  std::string method;
  double x_m = 0.0;          ///< final position, n frame (initial forward), m
  double y_m = 0.0;          ///< initial right, m
  double heading_deg = 0.0;  ///< clockwise positive, deg
  std::size_t samples = 0;
  legacy::Bias bias;         ///< V
  io::BiasSource bias_source = io::BiasSource::cal_file;
  std::filesystem::path out_dir;
  std::vector<std::string> files;  ///< outputs written into out_dir
  ClipSummary clipped;             ///< samples at an ADC rail or flagged saturated (all samples read)
};

/// File name of the track written by navigators other than legacy.
inline constexpr const char* kTrajectoryFile = "trajectory.csv";

/// Run the job. RequestError (field "method", "adc_bits", ...) for a bad request; InputError for bad
/// files (file, line, field), with no partial output left behind.
ProcessResult process(const ProcessRequest& request);

/// The same with the pipeline constants given (request.testbed and the overrides are ignored).
ProcessResult process(const ProcessRequest& request, const legacy::Params& params);

}  // namespace memsnav::app
