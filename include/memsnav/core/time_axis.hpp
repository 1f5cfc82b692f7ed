#pragma once
// The one list of time-column names and the one monotonic / duplicate / gap check of sample times.
// Every reader (recordings, tables, legacy folders, imu_tk, calibration inputs) feeds its times
// through TimeAxisCheck, so every command refuses the same files with the same file:line: field error.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav {

/// A time-column name and the nanoseconds per unit of its values.
struct TimeColumnName {
  std::string_view name;
  double ns_per_unit;
};

/// Accepted time-column names, in order of preference (the first present wins).
inline constexpr std::array<TimeColumnName, 9> kTimeColumns{{
    {"t_s", 1e9},
    {"sec", 1e9},
    {"time", 1e9},
    {"time_s", 1e9},
    {"timestamp", 1e9},
    {"t", 1e9},
    {"Time (s)", 1e9},
    {"t_ms", 1e6},
    {"t_ns", 1.0},
}};

/// A time column found in a header.
struct TimeColumn {
  std::size_t index = 0;     ///< column index
  std::string name;          ///< column name (the field named in errors)
  double ns_per_unit = 1e9;  ///< ns per value unit (1e9 for seconds)
};

/// The time column of a header. requested empty: the first of kTimeColumns present (nullopt if none).
/// requested given: that column (nullopt if absent); its scale from its unit (unit_from_channel_name:
/// s, ms, us, ns; seconds otherwise).
std::optional<TimeColumn> find_time_column(const std::vector<std::string>& columns, std::string_view requested = {});
/// The accepted names, comma separated, for messages ("t_s, sec, time, ...").
std::string time_column_names();

/// Options of the time-axis check.
struct TimeAxisOptions {
  /// What to do with a timestamp equal to the previous one. refuse: InputError "duplicated timestamp".
  /// keep: accepted as is and counted (loggers whose clock is coarser than their rate); the times
  /// handed on then only never decrease. nudge: counted, and push_value() returns the previous time
  /// + nudge_ns instead, so the times handed on strictly increase (a navigator integrates a
  /// nudge_ns step for that sample and the rest of the interval on the next one; no sample is
  /// dropped). A time below the previous raw time is still refused as going backwards.
  /// rate: this check treats the logger's times as under keep; io::open_source then rebuilds the times
  /// handed on from the sample rate (io/retimed_source.hpp: given, or estimated from a file's times)
  /// and checks the logger's times against them.
  enum class Duplicates { refuse, keep, nudge, rate } duplicates = Duplicates::refuse;
  /// The one clock rule (allan, psd, spec-check and every reader): the median and the mean of the
  /// first `probe` intervals are taken (the mean leaving out steps over 1000 x the median); the clock
  /// is bursty when median < mean / 2. A step longer than gap_factor x the reference interval is a
  /// gap; the reference is nominal_dt_ns when > 0, else the median of the probe. Bursty clocks use
  /// bursty_gap_factor x the mean instead.
  double gap_factor = 3.0;
  /// Fixed gap threshold, ns (overrides both factors when > 0; the probe's median, mean and
  /// burstiness are still measured).
  std::int64_t max_gap_ns = 0;
  /// Nominal interval, ns (0 = unknown: use the median of the first `probe` intervals).
  std::int64_t nominal_dt_ns = 0;
  /// Intervals looked at before the gap threshold is fixed. Gaps inside them are recorded when the
  /// threshold is fixed (settled() turns true), with their own lines.
  std::size_t probe = 20000;
  /// Bursty clocks (median interval < half the mean, e.g. buffered reads): steps shorter than
  /// bursty_gap_factor x the mean are delivery jitter, not gaps.
  double bursty_gap_factor = 100.0;
  /// Step given to a duplicated time under Duplicates::nudge, ns (> 0; 1 us: far below any IMU's
  /// interval, so a nudged time never passes the next real one).
  std::int64_t nudge_ns = 1000;
};

/// The duplicated-timestamp policy by name: "refuse", "keep", "nudge", "rate" (nullopt for any other text).
std::optional<TimeAxisOptions::Duplicates> duplicates_from_name(std::string_view name);
/// The policy's name, as duplicates_from_name reads it.
const char* duplicates_name(TimeAxisOptions::Duplicates policy);
/// Every name, for messages and help: "refuse | keep | nudge | rate".
std::string duplicates_names();

/// A time step recorded as a gap (not an error: the caller's policy splits, pools or refuses).
struct TimeGap {
  std::int64_t t_ns = 0;   ///< time of the sample after the gap
  std::int64_t dt_ns = 0;  ///< length of the step
  std::size_t line = 0;    ///< line of the sample after the gap
  std::uint64_t index = 0; ///< 0-based sample index of the sample after the gap
};

/// Strictly increasing times, checked sample by sample. Errors are InputError(file, line, field):
/// non-finite or out-of-range time ("time is not a finite number" / "time X s is out of range"),
/// where the range is that of int64 nanoseconds (|t| <= 9.2e18 ns, about 292 years): a finite time in
/// range that jumps far ahead (1e9 s in a 100 Hz file) is a gap, one beyond it (1e12 s) an error,
/// duplicate ("duplicate timestamp X s, same as line N (duplicated times are refused)"), decrease
/// ("time goes backwards: X s after Y s (line N)").
class TimeAxisCheck {
 public:
  /// file and field name the errors (field: the time column's name, "t_s" for recordings).
  TimeAxisCheck(std::string file, std::string field, TimeAxisOptions options = {});

  /// Convert a time value in column units (x ns_per_unit) to ns, refusing NaN/inf and values beyond
  /// +-9.2e18 ns (about 292 years), then push it. Returns the time in ns (under Duplicates::nudge a
  /// duplicated time comes back nudged: the time to use).
  std::int64_t push_value(double value, double ns_per_unit, std::size_t line);
  /// Check and record one sample time, ns.
  void push(std::int64_t t_ns, std::size_t line) {
    // Fast path (every sample of a clean file once settled): increasing, not a gap.
    if (settled_ && n_ > 0 && t_ns > prev_ns_ && (threshold_ns_ <= 0 || t_ns - prev_ns_ <= threshold_ns_)) {
      ++n_;
      prev_ns_ = t_ns;
      prev_line_ = line;
      return;
    }
    push_slow(t_ns, line);
  }

  std::uint64_t count() const { return n_; }
  /// Times equal to the previous one (kept or nudged).
  std::uint64_t duplicates() const { return duplicates_; }
  /// True once the gap threshold is fixed (after `probe` intervals, or at once with a nominal dt).
  bool settled() const { return settled_; }
  /// Fix the threshold now from the intervals seen (called by the reader at end of data).
  void finish();
  /// Gaps recorded so far, in time order.
  const std::vector<TimeGap>& gaps() const { return gaps_; }
  /// Threshold in use, ns (0 before settled()).
  std::int64_t gap_threshold_ns() const { return threshold_ns_; }
  /// Median interval of the probe (or nominal), ns; 0 when fewer than 2 samples.
  std::int64_t median_dt_ns() const { return median_ns_; }
  /// Mean interval over all samples, s; 0 when fewer than 2 samples.
  double mean_dt_s() const;
  /// Median < half the mean over the probe (timestamps come in bursts).
  bool bursty() const { return bursty_; }
  /// Mean interval of the probe, ns, leaving out steps over 1000 x the median (0 before settled()
  /// or with fewer than 2 samples).
  double probe_mean_dt_ns() const { return probe_mean_ns_; }
  /// Nominal interval judged from the probe, ns: the mean for a bursty clock, else the median.
  double nominal_dt_ns() const { return bursty_ ? probe_mean_ns_ : static_cast<double>(median_ns_); }
  std::optional<std::int64_t> first_ns() const { return n_ ? std::optional<std::int64_t>(first_ns_) : std::nullopt; }
  std::optional<std::int64_t> last_ns() const { return n_ ? std::optional<std::int64_t>(prev_ns_) : std::nullopt; }
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  void push_slow(std::int64_t t_ns, std::size_t line);
  void settle();
  std::string file_, field_;
  TimeAxisOptions opt_;
  std::uint64_t n_ = 0, duplicates_ = 0;
  std::int64_t first_ns_ = 0, prev_ns_ = 0;
  std::int64_t prev_raw_ns_ = 0;  // last time before nudging (Duplicates::nudge)
  std::size_t prev_line_ = 0;
  bool settled_ = false, bursty_ = false;
  std::int64_t threshold_ns_ = 0, median_ns_ = 0;
  double probe_mean_ns_ = 0.0;
  struct Step {
    std::int64_t t_ns, dt_ns;
    std::size_t line;
    std::uint64_t index;
  };
  std::vector<Step> probe_;
  std::vector<TimeGap> gaps_;
};

}  // namespace memsnav
