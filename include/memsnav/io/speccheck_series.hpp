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

#include "memsnav/sensor/profile.hpp"

namespace memsnav::io {

enum class Quantity { acceleration, angular_rate, temperature, voltage, unknown };

struct SeriesReadOptions {
  std::string channel;             ///< column name; empty = the only non-time column
  std::optional<double> rate_hz;   ///< overrides the rate from timestamps/metadata, Hz
  std::optional<int> adc_bits;     ///< for the counts range check (0 .. 2^bits - 1)
};

struct Series {
  std::string file;
  std::string channel;             ///< column read
  std::string unit_suffix;         ///< "g", "dps", "counts", "V", ... ("" when none)
  Quantity quantity = Quantity::unknown;
  std::vector<double> values;      ///< as in the file (unit of the suffix)
  std::vector<double> t_s;         ///< timestamps, s (empty when the file has none)
  double rate_hz = 0.0;            ///< sample rate used, Hz
  std::string rate_note;           ///< how the rate was found (and whether timestamps are bursty)
  std::vector<std::pair<std::string, std::string>> metadata;  ///< '#' key: value lines
};

/// Read one channel. Errors (InputError naming file, line, field): unknown channel (lists the
/// columns), non-finite values, timestamps not strictly increasing, counts out of range or not
/// integral, no rate (no time column, no "# rate_hz:", no rate_hz option), fewer than 2 rows.
Series read_series(const std::filesystem::path& path, const SeriesReadOptions& options);

/// Quantity implied by a channel name: acc_* or _g/_mg/_mps2 -> acceleration, gyro_*_{dps,radps,counts}
/// or _dps/_radps -> angular rate, *temp* -> temperature, else from the suffix.
Quantity quantity_of(const std::string& channel);
/// Unit suffix of a channel name (text after the last '_' when it is a known unit), else "".
std::string unit_suffix_of(const std::string& channel);

/// Scale from the file's unit to SI (m/s^2 or rad/s) for a series. _counts: volts per count from adc,
/// then 1/sensitivity; _V: 1/sensitivity (needs `sensor`). Returns nullopt when no SI scale is known
/// (then the PSD stays in the file's unit). why receives a sentence describing the conversion.
std::optional<double> si_scale(const Series& s, const sensor::AnalogSensorProfile* sensor,
                               const std::optional<sensor::AdcConfig>& adc, std::string& why);

}  // namespace memsnav::io
