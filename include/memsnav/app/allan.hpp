#pragma once
// The `allan` job: Allan-family deviations of chosen channels of one file, streamed (memory independent
// of the record length), with gap detection, confidence intervals, noise types and noise-term fits.
// Policy lives here (tau grid, memory budget of the exact rings, gap threshold, default channel); the
// file format, the result type and its writers (JSON, imu.yaml, figure) are io's (io/allan_io.hpp).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/allan/allan.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/allan_io.hpp"

namespace memsnav::app {

enum class TauGrid { octave, per_decade, all, list };

struct AllanRequest {
  std::filesystem::path file;           ///< any table the reader accepts (CSV/whitespace, .xz, one number per line)
  std::vector<std::string> channels;    ///< column names; empty = the first non-time column
  std::string time_column;              ///< empty = the standard time columns (a "_ns" suffix means ns)
  std::optional<double> rate_hz;        ///< Hz; sample rate when there is no time column (overrides it)
  bool integrated = false;              ///< samples are phase/angle (integrated) rather than rate
  allan::Kind kind = allan::Kind::oadev;
  TauGrid taus = TauGrid::octave;
  int per_decade = 10;                  ///< TauGrid::per_decade: averaging times per decade, 1..1000
  std::vector<double> taus_s;           ///< TauGrid::list: averaging times, s (> 0)
  std::optional<double> max_gap_s;      ///< s (> 0); a time step above this splits the record
  /// Duplicated timestamps: refuse (unset: the format's default), keep, nudge (io::SourceOptions::time_policy).
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  std::size_t skip_rows = 0;            ///< lines skipped at the very start of a table (a logger's truncated first line)
  double gap_factor = 3.0;              ///< regular clocks: a gap is dt > gap_factor * median dt (> 1)
  std::size_t max_exact_m = 0;          ///< 0 = automatic (see allan::StreamOptions)
  std::string unit;                     ///< unit when the name has no suffix: dps radps g mg mps2 counts V mV
  double confidence = allan::kOneSigmaConfidence;  ///< two-sided confidence of the bounds, (0, 1)
  ProgressFn progress;                  ///< ("rows", rows so far, 0) every 2^20 rows
};

/// The result: one io::AllanRun (file, clock, gaps, notes, per-channel points and fits), so io's
/// writers (allan_json, write_imu_yaml, write_allan_plot) take it as it is.
using AllanResult = io::AllanRun;

/// Reads request.file once (plus a look at its first rows for the clock) and computes the deviations.
/// RequestError naming the field for a bad request (per_decade, taus_s, max_gap_s, rate_hz, unit, ...);
/// InputError (file, line, field) for bad data (missing column, time not increasing, non-finite or
/// unphysical values, no clock).
AllanResult allan(const AllanRequest& request);

}  // namespace memsnav::app
