#pragma once
// The `psd` job: Welch power spectral density of one channel and its noise density in a band, compared
// with a sensor profile's datasheet density (docs/spectral.md). Policy lives here: clock and gaps (the
// same rule as app::allan), Welch segment length, default band, the profile's SI conversion and RC
// filter. The CLI prints the result and writes the CSV and the figure.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/allan_io.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/sensor/profile.hpp"
#include "memsnav/spectral/welch.hpp"

namespace memsnav::app {

struct PsdRequest {
  std::filesystem::path file;
  std::string channel;                       ///< column; empty = the only non-time column
  std::string time_column;                   ///< empty = the standard time columns (see io::find_time_column)
  std::string unit;                          ///< unit when the name has no suffix (io::allan_unit's list)
  std::optional<double> rate_hz;             ///< Hz, > 0: overrides timestamps and '# rate_hz:' (no gap check)
  std::optional<double> max_gap_s;           ///< s, > 0: a time step above this splits the record
  /// Duplicated timestamps: refuse (unset: the format's default), keep, nudge (io::SourceOptions::time_policy).
  std::optional<TimeAxisOptions::Duplicates> time_policy;
  std::size_t skip_rows = 0;                 ///< lines skipped at the very start of a table
  std::string profile;                       ///< sensor profile or test bed (name in profiles/ or path); "" = none
  std::optional<double> filter_fc_hz;        ///< Hz, > 0: RC corner to divide out (default: the test bed's)
  bool filter_correction = true;             ///< false: do not divide the filter response out
  std::size_t segment = 0;                   ///< Welch segment length, samples (0 = automatic)
  double overlap = 0.5;                      ///< [0, 1)
  spectral::Window window = spectral::Window::hann;
  spectral::Detrend detrend = spectral::Detrend::mean;
  std::optional<std::pair<double, double>> band_hz;  ///< F1, F2 in Hz, 0 <= F1 < F2 (default 0.01..0.1 x rate)
};

struct PsdResult {
  std::string file, channel;
  std::string unit_suffix;                   ///< "g", "dps", "counts", ... ("" when none)
  Quantity quantity = Quantity::unknown;        ///< channel_quantity of the channel
  double rate_hz = 0.0;                      ///< Hz
  std::string rate_note;                     ///< how the rate was found
  std::size_t samples = 0;                   ///< samples in the spectrum (all segments)
  std::size_t clipped = 0;                   ///< samples read at an ADC rail or flagged saturated
  std::vector<io::AllanGap> gaps;            ///< time steps that split the record
  std::vector<std::string> notes;            ///< for the user (gaps, pieces too short to use)
  std::string conversion;                    ///< how the channel was converted to SI (or why not)
  bool si = false;                           ///< the spectrum is in SI (m/s^2 or rad/s)
  spectral::WelchOptions welch;              ///< options used (segment length chosen)
  spectral::PsdResult psd;                   ///< pooled over the contiguous pieces, unit^2/Hz
  spectral::NoiseDensity density;            ///< over the band
  double filter_fc_hz = 0.0;                 ///< RC corner divided out, Hz (0 = none)
  std::string filter_note;                   ///< where the corner came from
  std::optional<sensor::AnalogSensorProfile> sensor;  ///< the profile's sensor for this channel
  double datasheet_density = sensor::kNaN;   ///< SI/sqrt(Hz), NaN when unknown
  double quantisation_floor = sensor::kNaN;  ///< SI/sqrt(Hz) (counts with a test bed), NaN otherwise
  double psd_integral = 0.0;                 ///< integral of the PSD over 0..Nyquist (a variance), unit^2
  // Display: ug/sqrt(Hz) for accelerations, deg/s/sqrt(Hz) for rates, else the file's unit.
  double display_factor = 1.0;              ///< SI density -> display unit
  std::string display_unit, si_unit;
};

/// RequestError naming the field (rate_hz, max_gap_s, segment, overlap, band_hz, filter_fc_hz, channel,
/// unit); InputError (file, line, field) for bad data, no usable rate, or a band without a bin.
PsdResult psd(const PsdRequest& request);

}  // namespace memsnav::app
