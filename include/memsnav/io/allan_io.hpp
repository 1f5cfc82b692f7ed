#pragma once
// File side of `memsnav allan`: the result of a run (computed by app::allan) and its writers: the JSON
// result, the human fit table, the Kalibr-style imu.yaml and the log-log figure.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/allan/allan.hpp"

namespace memsnav::io {

/// A channel's unit as the Allan tables use it (from the core unit table, unit_info).
struct AllanUnit {
  std::string label = "units";   ///< e.g. "deg/s"
  std::string quantity = "other";  ///< "gyro" (angular rate), "accel" (acceleration) or "other"
  double to_si = 0.0;            ///< factor to rad/s or m/s^2; 0 when there is no SI meaning (counts)
};
/// Unit of a column from its name (unit_from_channel_name), or from `unit_override` when given
/// (unit_from_string: dps, radps, g, mg, mps2, counts, V, mV, ...). An unknown override gives nullopt.
std::optional<AllanUnit> allan_unit(const std::string& column, const std::string& unit_override = "");

struct AllanGap {
  double t_s = 0.0;   ///< time of the sample after the gap
  double dt_s = 0.0;  ///< length of the time step
  std::size_t line = 0;
};

struct AllanChannelResult {
  std::string name;
  AllanUnit unit;
  std::vector<allan::TauPoint> points;
  std::vector<double> skipped_tau_s;  ///< requested taus without a single term (record too short)
  allan::NoiseFit fit;
  std::uint64_t n = 0;  ///< samples used
  std::uint64_t clipped = 0;  ///< samples at an ADC rail or flagged saturated (included in the estimate)
};

struct AllanRun {
  std::string file;
  allan::Kind kind = allan::Kind::oadev;
  bool integrated = false;
  double rate_hz = 0.0;
  std::string rate_source;  ///< how the rate was obtained
  bool bursty_time = false; ///< timestamps come in bursts (median dt < half the mean dt)
  std::uint64_t rows = 0;
  std::size_t segments = 1;
  std::vector<AllanGap> gaps;
  std::vector<std::string> notes;  ///< messages for the user (skipped taus, rounding, ...)
  std::vector<AllanChannelResult> channels;
};

/// {"channel", "unit", "kind", "rate_hz", "n", "tau_s", "adev", "adev_lo", "adev_hi", "n_terms",
///  "alpha", "edf", "exact", "fit", "gaps", "skipped_tau_s"} as one JSON text.
std::string allan_json(const AllanRun& run, const AllanChannelResult& ch);
/// Human-readable fit table (each parameter with units, tau range and method).
std::string allan_fit_table(const AllanChannelResult& ch);
/// Kalibr imu.yaml from the gyro and accelerometer channels of the run (largest axis value per type).
void write_imu_yaml(const std::filesystem::path& out, const AllanRun& run);
/// Log-log figure with error bars and the fitted lines.
void write_allan_plot(const std::filesystem::path& out, const AllanRun& run);

}  // namespace memsnav::io
