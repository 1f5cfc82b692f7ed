#pragma once
// Helpers shared by the allan, psd and spec-check jobs: the probe length of the one clock rule
// (TimeAxisOptions), cutting an in-memory series at the reader's gaps, and pooled Welch spectra.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/io/allan_io.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/spectral/welch.hpp"

namespace memsnav::app::detail {

/// The first steps of a record a clock is judged on (TimeAxisOptions::probe; every job the same).
inline constexpr std::size_t kClockProbeSteps = 20000;

/// A series read into memory, cut at its gaps: [begin, end) index ranges into s.values.
struct Pieces {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  std::vector<io::AllanGap> gaps;
  double rate_hz = 0.0;  ///< Hz: given, from '# rate_hz:', or the mean interval within the pieces
  std::string rate_note;
};

/// Cuts s at the gaps the reader's time-axis check recorded (s.gap_before: the one clock rule) and
/// takes the rate from the mean interval within the pieces. A series with a given or metadata rate
/// (s.rate_hz > 0) or without timestamps is one piece.
Pieces cut_at_gaps(const io::Series& s);

/// Welch PSD (unit of x ^2/Hz) over each piece long enough for one segment, averaged with the number of
/// segments as weight: the pooled estimate of one long record (a single piece gives exactly welch_psd).
/// used receives the samples in the spectrum; a note lists the pieces too short to use.
spectral::PsdResult pooled_welch(const std::vector<double>& x, const Pieces& pieces, double rate_hz,
                                 const spectral::WelchOptions& wo, std::size_t& used, std::vector<std::string>& notes);

}  // namespace memsnav::app::detail
