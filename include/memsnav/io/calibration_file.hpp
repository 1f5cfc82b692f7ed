#pragma once
// Calibration results as documented YAML files (format in docs/calibration-basic.md) and a versioned
// store: <root>/<serial>/<YYYYmmddTHHMMSSZ>_<method>.yaml. Saving is atomic and never overwrites an
// existing record (a clash in the same second gets a _2, _3 ... suffix). Any calibration method
// (bias averaging, +-1 g tumble, gyro rate table, multi-position) stores its result through this API.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace memsnav::io {

/// A recording a calibration was computed from, identified without hashing: path, size, mtime.
struct SourceRecording {
  std::string path;
  std::uintmax_t size_bytes = 0;
  std::string mtime_utc;           ///< ISO-8601 "2026-12-13T12:00:00Z", empty when unknown
  std::string role;                ///< what it was used for: "still", "plus_1g", "rotating", ...
};

struct CalibrationRecord {
  static constexpr int kFormatVersion = 1;
  int format_version = kFormatVersion;
  std::string sensor_serial;       ///< unit identifier; [A-Za-z0-9._-]+ (it names a folder)
  std::string profile;             ///< sensor/test-bed profile name the figures refer to
  std::string created_utc;         ///< ISO-8601 UTC, e.g. "2026-12-13T12:34:56Z"
  std::string method;              ///< "bias-average", "tumble-1g", "gyro-rate", "multi-position", ...
  std::vector<SourceRecording> sources;
  /// Results as unit-suffixed names in order, e.g. {"acc_x_bias_V", 2.512}, {"gyro_z_sf_mV_per_dps", 11.687}.
  std::vector<std::pair<std::string, double>> parameters;
  /// Named matrices for multi-axis models (e.g. "misalignment", "scale"), any size.
  std::map<std::string, Eigen::MatrixXd> matrices;
  std::vector<std::string> notes;  ///< free text lines

  /// Parameter by exact name, or nullopt.
  std::optional<double> parameter(const std::string& name) const;
};

/// Current UTC time as ISO-8601 "YYYY-mm-ddTHH:MM:SSZ".
std::string now_utc_iso8601();
/// Describe a file on disk (size, mtime) for CalibrationRecord::sources. Throws InputError if missing.
SourceRecording describe_source(const std::filesystem::path& path, const std::string& role);

/// Serialize to the documented YAML text / parse it back (InputError naming file, line, key on defects).
std::string to_yaml(const CalibrationRecord& rec);
CalibrationRecord parse_calibration(const std::string& yaml_text, const std::string& source_name);
/// Read / write one calibration file (write is atomic).
CalibrationRecord read_calibration(const std::filesystem::path& path);
void write_calibration(const std::filesystem::path& path, const CalibrationRecord& rec);

/// The versioned store rooted at a folder.
class CalibrationStore {
 public:
  explicit CalibrationStore(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  /// Save a new record (created_utc filled with now when empty); returns its id
  /// "<serial>/<YYYYmmddTHHMMSSZ>_<method>[_N]". Never overwrites.
  std::string save(const CalibrationRecord& rec);
  /// Ids of all records, optionally for one serial, oldest first (ids sort chronologically).
  std::vector<std::string> list(const std::string& serial = "") const;
  /// Id of the newest record of a serial (optionally of one method), or nullopt.
  std::optional<std::string> latest(const std::string& serial, const std::string& method = "") const;
  /// Load a record by id (as returned by save/list).
  CalibrationRecord load(const std::string& id) const;
  /// File path of an id.
  std::filesystem::path path_of(const std::string& id) const;

 private:
  std::filesystem::path root_;
};

}  // namespace memsnav::io
