#pragma once
// One channel of a recording as a uniformly sampled series, for `memsnav psd` and `memsnav spec-check`.
// Reads any table TableReader reads: CSV/whitespace with a header (named channel), legacy
// one-number-per-line files (column "c0"), project recordings (t_s column, "# rate_hz:" metadata),
// plain or .xz. Converts the channel to SI from its unit suffix (_g, _mg, _mps2, _dps, _radps; _counts
// and _V need a sensor scale, see to_si()).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"
#include "memsnav/io/allan_io.hpp"
#include "memsnav/io/table_reader.hpp"
#include "memsnav/sensor/profile.hpp"

namespace memsnav::io {

/// The time column of a table by the one list (core find_time_column, kTimeColumns): `requested` when
/// given (InputError listing the columns when absent), else the first accepted name present. to_s
/// receives the factor to seconds from the column's unit (1 for seconds, 1e-9 for t_ns). nullopt when
/// there is none.
std::optional<std::size_t> find_time_column(const TableReader& table, const std::string& requested, double& to_s);

/// Largest magnitude a sample of a channel in `unit` can physically have, in the channel's unit:
/// 1e5 rad/s for angular rates, 1e6 m/s^2 for accelerations (1e5 g), 2^32 for counts, 1e4 V for
/// voltages, 1e100 for unknown units (keeps squared sums of any length finite). A larger finite value
/// (e.g. 1e308 from a corrupt line) is refused rather than turned into inf by the estimators.
double physical_limit(const AllanUnit& unit);
/// InputError(file, line, field, ...) when |v| > limit (values are finite here: the table reader
/// refuses NaN/inf).
void check_physical(double v, double limit, const AllanUnit& unit, const std::string& file, std::size_t line,
                    const std::string& field);

struct SeriesReadOptions {
  std::string channel;             ///< column name; empty = the only non-time column
  std::optional<double> rate_hz;   ///< overrides the rate from timestamps/metadata, Hz
  std::optional<int> adc_bits;     ///< for the counts range check (0 .. 2^bits - 1)
  std::string time_column;         ///< empty = find_time_column's list
  std::string unit;                ///< unit when the name has no suffix (see allan_unit); "" = suffix
};

struct Series {
  std::string file;
  std::string channel;             ///< column read
  Unit unit = Unit::unitless;      ///< from the name (unit_from_channel_name) or SeriesReadOptions::unit
  std::string unit_suffix;         ///< unit_suffix(unit): "g", "dps", "counts", "V", ... ("" when none)
  Quantity quantity = Quantity::unknown;  ///< channel_quantity(channel, unit)
  std::vector<double> values;      ///< as in the file (unit of the suffix)
  std::vector<double> t_s;         ///< timestamps, s (empty when the file has none)
  std::vector<std::size_t> t_line; ///< file line of each timestamp (for gap messages)
  std::string time_column;         ///< column the timestamps came from ("" when none)
  double rate_hz = 0.0;            ///< sample rate used, Hz
  std::string rate_note;           ///< how the rate was found (and whether timestamps are bursty)
  std::vector<std::pair<std::string, std::string>> metadata;  ///< '#' key: value lines
};

/// Read one channel into memory. Errors (InputError naming file, line, field): unknown channel (lists
/// the columns), non-finite or unphysical values (physical_limit), timestamps not strictly increasing,
/// counts out of range or not integral, fewer than 2 rows. The rate is not decided here (see
/// app::psd): rate_hz stays 0 unless options.rate_hz or a "# rate_hz:" line gives it.
Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options);

/// Scale from the file's unit to SI (m/s^2 or rad/s) for a series. _counts: volts per count from adc,
/// then 1/sensitivity; _V: 1/sensitivity (needs `sensor`). Returns nullopt when no SI scale is known
/// (then the PSD stays in the file's unit). why receives a sentence describing the conversion.
std::optional<double> si_scale(const Series& s, const sensor::AnalogSensorProfile* sensor,
                               const std::optional<sensor::AdcConfig>& adc, std::string& why);

}  // namespace memsnav::io
