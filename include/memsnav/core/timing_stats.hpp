#pragma once
// Timing statistics of a recording (issue 10 section 1): rate, interval jitter, gaps and dropped frames.
// The report lost accuracy to 0.165 s +- 1 ms sampling intervals and to occasional 0.26 s gaps it could
// not see until afterwards; every `memsnav record` run measures these as it goes and stores them.
// Pure and streaming: one add() per frame, constant memory (the gap list is capped), no clock.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace memsnav {

struct TimingOptions {
  /// Nominal interval between frames, ns (0 = unknown: the mean of the first `reference_intervals`
  /// intervals becomes the reference).
  std::int64_t nominal_interval_ns = 0;
  /// An interval longer than gap_factor x the reference interval is a gap (1.5: the report's 0.26 s
  /// steps against 0.165 s are gaps, its +-1 ms jitter is not).
  double gap_factor = 1.5;
  /// Intervals averaged for the reference when nominal_interval_ns is 0.
  std::size_t reference_intervals = 16;
  /// Gaps listed individually (the count goes on beyond that).
  std::size_t max_listed_gaps = 20;
};

/// One interval recorded as a gap.
struct TimingGap {
  std::int64_t t_ns = 0;         ///< time of the frame after the gap, ns
  std::int64_t interval_ns = 0;  ///< length of the interval, ns
};

/// What TimingStats measured.
struct TimingSummary {
  std::uint64_t frames = 0;             ///< frames added
  std::int64_t first_t_ns = 0;          ///< time of the first frame, ns
  std::int64_t last_t_ns = 0;           ///< time of the last frame, ns
  double duration_s = 0.0;              ///< last - first, s
  double rate_hz = 0.0;                 ///< (frames - 1) / duration, Hz (0 with fewer than 2 frames)
  double interval_mean_s = 0.0;         ///< mean interval, s
  double interval_std_s = 0.0;          ///< standard deviation of the intervals (the jitter), s
  double interval_min_s = 0.0;          ///< shortest interval, s
  double interval_max_s = 0.0;          ///< longest interval, s
  double reference_interval_s = 0.0;    ///< interval the gap threshold is based on, s
  double gap_threshold_s = 0.0;         ///< intervals longer than this are gaps, s
  std::uint64_t gaps = 0;               ///< intervals over the threshold
  std::vector<TimingGap> gap_list;      ///< the first max_listed_gaps of them
  std::uint64_t sequence_gaps = 0;      ///< jumps of more than one in the frame sequence number
  std::uint64_t dropped_frames = 0;     ///< frames missing in those jumps (sum of jump - 1)
  std::uint64_t sequence_resets = 0;    ///< sequence numbers that did not increase (device restarted)
};

/// Streaming accumulator. Frames must come in time order (sources guarantee it); a time that does not
/// increase counts as an interval of 0.
class TimingStats {
 public:
  explicit TimingStats(TimingOptions options = {});
  /// One frame: its time (ns) and sequence number (Frame::seq).
  void add(std::int64_t t_ns, std::uint64_t seq);
  /// The statistics so far.
  TimingSummary summary() const;
  std::uint64_t frames() const { return frames_; }

 private:
  void count_gap(std::int64_t t_ns, std::int64_t dt_ns);
  TimingOptions opt_;
  std::uint64_t frames_ = 0;
  std::int64_t first_t_ = 0, last_t_ = 0;
  std::uint64_t last_seq_ = 0;
  // Welford running mean / M2 of the intervals, s.
  double mean_ = 0.0, m2_ = 0.0;
  std::int64_t min_dt_ = 0, max_dt_ = 0;
  std::int64_t reference_ns_ = 0;               // 0 until known
  std::vector<std::int64_t> early_;             // intervals before the reference is known
  std::uint64_t gaps_ = 0;
  std::vector<TimingGap> gap_list_;
  std::uint64_t seq_gaps_ = 0, dropped_ = 0, resets_ = 0;
};

}  // namespace memsnav
