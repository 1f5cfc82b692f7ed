#pragma once
// One channel of a recording as a uniformly sampled series, for `memsnav psd`.
// Reads any table the csv source reads: CSV/whitespace with a header (named channel), legacy
// one-number-per-line files (column "c0"), project recordings (t_s column, "# rate_hz:" metadata),
// plain or .xz. Converts the channel to SI from its unit suffix (_g, _mg, _mps2, _dps, _radps; _counts
// and _V need a sensor scale, see to_si()).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/allan_io.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::io {

struct SeriesReadOptions {
  std::string channel;             ///< column name; empty = the only non-time column
  std::optional<double> rate_hz;   ///< overrides the rate from timestamps/metadata, Hz; under the time
                                   ///< policy rate the rate the times are rebuilt from
                                   ///< (io/retimed_source.hpp)
  std::optional<int> adc_bits;     ///< for the counts range check (0 .. 2^bits - 1)
  std::string time_column;         ///< empty = find_time_column's list
  std::string unit;                ///< unit when the name has no suffix (see allan_unit); "" = suffix
  /// Duplicated timestamps (SourceOptions::time_policy): refuse, keep (loggers with a coarse clock), nudge,
  /// rate (times rebuilt from the rate).
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  std::size_t skip_rows = 0;          ///< lines skipped at the very start of a table (SourceOptions::skip_rows)
  std::optional<double> max_gap_s; ///< fixed gap threshold, s (TimeAxisOptions::max_gap_ns); else the one clock rule
};

struct Series {
  std::string file;
  std::string channel;             ///< column read
  Unit unit = Unit::unitless;      ///< from the name (unit_from_channel_name) or SeriesReadOptions::unit
  std::string unit_suffix;         ///< unit_suffix(unit): "g", "dps", "counts", "V", ... ("" when none)
  Quantity quantity = Quantity::unknown;  ///< channel_quantity(channel, unit)
  std::vector<double> values;      ///< as in the file (unit of the suffix)
  std::size_t clipped = 0;         ///< values at an ADC rail or flagged saturated (kept in values)
  std::vector<double> t_s;         ///< timestamps, s (empty when the file has none)
  std::vector<std::size_t> t_line; ///< file line of each timestamp (for gap messages)
  std::vector<std::size_t> gap_before;  ///< indices of samples preceded by a time gap (TimeAxisCheck)
  double gap_threshold_s = 0.0;    ///< step above which a gap was recorded, s (0 without timestamps)
  bool bursty_time = false;        ///< timestamps come in bursts (TimeAxisCheck::bursty)
  std::string time_column;         ///< column the timestamps came from ("" when none)
  double rate_hz = 0.0;            ///< sample rate used, Hz
  std::string rate_note;           ///< how the rate was found (and whether timestamps are bursty)
  std::string retime_note;         ///< io::retime_note when the times were rebuilt (time policy rate)
  std::vector<std::pair<std::string, std::string>> metadata;  ///< '#' key: value lines
};

/// Read one channel into memory through the one reading path (open_source "csv:", ChannelStream):
/// every check of the csv source applies (InputError naming file, line, field: unknown channel listing
/// the channels, non-finite or unphysical values, the one time-axis check, counts not integral or out
/// of range when the bits are known, fewer than 2 rows). Gaps are those of the time-axis check. The
/// rate is not decided here (see app::psd): rate_hz stays 0 unless options.rate_hz or a "# rate_hz:"
/// line gives it.
Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options);

/// Scale from the file's unit to SI (m/s^2 or rad/s) for a series. _counts: volts per count from adc,
/// then 1/sensitivity; _V: 1/sensitivity (needs `sensor`). Returns nullopt when no SI scale is known
/// (then the PSD stays in the file's unit). why receives a sentence describing the conversion.
std::optional<double> si_scale(const Series& s, const sensor::AnalogSensorProfile* sensor,
                               const std::optional<sensor::AdcConfig>& adc, std::string& why);

}  // namespace memsnav::io
