#pragma once
// The time policy "rate" (TimeAxisOptions::Duplicates::rate, --time-policy rate): the sample times
// handed on are rebuilt from the nominal sample rate, t_i = t_anchor + (i - i_anchor) / rate, anchored
// at the first logger time (and anew after a time gap the caller splits at). For loggers whose clock is
// coarser than their rate (the x-io NGIMU repeats times and then catches up).
//
// The rate: the one given (SourceOptions::table_rate_hz), else for a file the logger's own mean rate
// (estimate_rate_hz: (t_last - t_first) / (n - 1) within the segments between gaps of more than
// kRetimeJitterPeriods + 1 periods; the file is read once more for it), else for a stream the rate the
// device reports (RecordingInfo::rate_hz); a stream with neither is refused (InputError naming the spec
// and "rate_hz": its timestamps cannot be averaged before they are read).
//
// The logger's times are still checked, sample by sample, with InputError(file, line, field):
//   * a time below the previous one ("time goes backwards"; equal times are counted, not refused);
//   * a logger time further than kRetimeJitterPeriods periods + kRetimeRateTolerance x the time since
//     the anchor from its rebuilt time (the rate disagrees with the logger's clock);
//   * a time gap: a step of more than max(kRetimeJitterPeriods + 1 periods, the gap threshold of
//     TimeAxisOptions: gap_factor periods or max_gap_ns) that leaves the logger time more than two
//     periods past the previous rebuilt time. Refused unless the caller splits at gaps
//     (SourceOptions::splits_time_gaps: allan, psd), when the grid is anchored anew at the
//     logger time after the gap and time_axis() records the gap at that sample.
// Shorter steps are the logger clock's jitter and are absorbed by the grid.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "memsnav/core/source.hpp"
#include "memsnav/core/time_axis.hpp"

namespace memsnav::io {

struct SourceOptions;

/// How the sample times were rebuilt (RetimedSource::retime, retime_info).
struct RetimeInfo {
  double rate_hz = 0.0;                 ///< rate of the rebuilt times, Hz
  bool rate_given = false;              ///< true: the rate was given; false: estimated from the timestamps
  bool rate_of_source = false;          ///< the rate is the one the stream reports (RecordingInfo::rate_hz)
  std::uint64_t logger_duplicates = 0;  ///< logger times equal to the previous one
  double max_offset_s = 0.0;            ///< largest |logger time - rebuilt time| so far, s
  std::uint64_t segments = 1;           ///< grids: 1 + the time gaps at which the grid was anchored anew
};

/// Half-width of the band of logger-clock jitter around the rebuilt times, in sample periods.
inline constexpr double kRetimeJitterPeriods = 16.0;
/// Rate error accepted between a given rate and the logger's clock, as a fraction of the time since
/// the anchor (1 %: crystal clocks and the nominal rates of MEMS IMUs agree better than that).
inline constexpr double kRetimeRateTolerance = 0.01;

/// Settings of a RetimedSource.
struct RetimeOptions {
  double rate_hz = 0.0;        ///< rate of the rebuilt times, Hz (> 0, at most 1e9)
  bool rate_given = false;     ///< the rate was given (else estimated), for the report
  bool rate_of_source = false; ///< it is the rate the stream reports (RecordingInfo::rate_hz)
  bool split_gaps = false;     ///< anchor anew at a time gap (the caller splits); false: refuse it
  TimeAxisOptions time;        ///< gap_factor and max_gap_ns of the logger's time check
};

/// The logger's mean rate, Hz, from every frame of `src` (read to its end): (t_last - t_first) / (n - 1)
/// within the segments between steps of more than kRetimeJitterPeriods + 1 periods (iterated from the
/// whole-record mean until the segments no longer change). InputError(file, 0, field) for fewer than
/// 3 frames or times that never advance.
double estimate_rate_hz(Source& src);

class RetimedSource : public Source {
 public:
  /// inner: the source with the logger's times (its own check under Duplicates::rate, i.e. keep).
  /// Throws std::invalid_argument for a null source or a rate outside (0, 1e9] Hz.
  RetimedSource(std::unique_ptr<Source> inner, RetimeOptions options);

  const Layout& layout() const override { return inner_->layout(); }
  /// The inner info with time_source saying how the times were rebuilt.
  const RecordingInfo& info() const override { return info_; }
  /// How the times were rebuilt, up to the last frame.
  const RetimeInfo& retime() const { return retime_; }
  bool next(Frame& out) override;
  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override;
  /// The inner counters, with the logger's repeated times and the gaps of the rebuilt axis.
  SourceStats stats() const override;
  SourcePosition position() const override { return inner_->position(); }
  std::size_t position_line() const override { return inner_->position_line(); }
  /// The check of the rebuilt times: nominal interval 1 / rate, gaps where the grid was anchored anew.
  const TimeAxisCheck* time_axis() const override { return &axis_; }

 private:
  void retime(Frame& f);
  [[noreturn]] void fail(const std::string& message) const;
  std::unique_ptr<Source> inner_;
  RetimeOptions opt_;
  RecordingInfo info_;
  RetimeInfo retime_;
  TimeAxisCheck axis_;
  std::string field_;
  double period_ns_ = 0.0, gap_ns_ = 0.0;
  std::uint64_t n_ = 0, anchor_index_ = 0;
  std::int64_t anchor_ns_ = 0, prev_logger_ns_ = 0, prev_out_ns_ = 0;
  std::size_t prev_line_ = 0;
};

/// The time policy "rate" around a source opened with it (called by open_source): `open` opens the
/// source with the logger's times; `file` says it can be opened again to estimate the rate (a stream
/// cannot). Rate from options.table_rate_hz, else estimated (file) or the stream's info().rate_hz.
std::unique_ptr<Source> open_retimed(const std::function<std::unique_ptr<Source>()>& open, bool file,
                                     const std::string& spec, const SourceOptions& options);

/// The RetimedSource's report when `src` is one (or paces one: replay:), else nullptr.
const RetimeInfo* retime_info(const Source& src);

/// One line for the reports: "times rebuilt at 397.376 Hz (estimated from the timestamps: ...)".
std::string retime_note(const RetimeInfo& r);

}  // namespace memsnav::io
