#pragma once
// The sample-clock policy shared by the allan, psd and spec-check jobs: from the time steps of a
// record, the nominal interval and the step above which the record is split (a gap).
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsnav/io/allan_io.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/spectral/welch.hpp"

namespace memsnav::app::detail {

struct ClockRule {
  double tau0_s = 0.0;   ///< nominal interval, s: the median step, or the mean when timestamps come in bursts
  double gap_s = 0.0;    ///< a step above this is a gap, s
  double median_s = 0.0;
  double mean_s = 0.0;
  bool bursty = false;   ///< median step < half the mean step (buffered delivery)
};

/// The first steps of a record a clock is judged on (both jobs look at the same rows).
inline constexpr std::size_t kClockProbeSteps = 20000;

/// dts: positive time steps, s (at least 2; reordered). Steps above 1000 x median are left out of the
/// mean. Regular clocks: gap = gap_factor x median.
/// Bursty clocks (buffered reads): a long step followed by a catch-up is delivery jitter, not lost
/// samples (mpu6050-set2: steps up to 0.5 s, then 104-110 Hz for the next 500 samples), so only steps
/// above 100 mean intervals count as gaps there. max_gap_s, when given, overrides both.
ClockRule clock_rule(std::vector<double>& dts, std::optional<double> max_gap_s, double gap_factor);

/// A series read into memory, cut at its gaps: [begin, end) index ranges into s.values.
struct Pieces {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  std::vector<io::AllanGap> gaps;
  double rate_hz = 0.0;  ///< Hz: given, from '# rate_hz:', or the mean interval within the pieces
  std::string rate_note;
};

/// Applies the clock rule to s.t_s (the first kClockProbeSteps steps decide it, as in app::allan):
/// splits at every step above the gap threshold and takes the rate from the mean interval within the
/// pieces. A series with a given or metadata rate (s.rate_hz > 0) or without timestamps is one piece.
Pieces cut_at_gaps(const io::Series& s, std::optional<double> max_gap_s);

/// Welch PSD (unit of x ^2/Hz) over each piece long enough for one segment, averaged with the number of
/// segments as weight: the pooled estimate of one long record (a single piece gives exactly welch_psd).
/// used receives the samples in the spectrum; a note lists the pieces too short to use.
spectral::PsdResult pooled_welch(const std::vector<double>& x, const Pieces& pieces, double rate_hz,
                                 const spectral::WelchOptions& wo, std::size_t& used, std::vector<std::string>& notes);

}  // namespace memsnav::app::detail
