#include "memsnav/core/timing_stats.hpp"

#include <algorithm>
#include <cmath>

#include "memsnav/core/time.hpp"

namespace memsnav {

TimingStats::TimingStats(TimingOptions options) : opt_(options) {
  if (opt_.nominal_interval_ns > 0) reference_ns_ = opt_.nominal_interval_ns;
  if (opt_.reference_intervals == 0) opt_.reference_intervals = 1;
}

void TimingStats::count_gap(std::int64_t t_ns, std::int64_t dt_ns) {
  if (static_cast<double>(dt_ns) <= opt_.gap_factor * static_cast<double>(reference_ns_)) return;
  ++gaps_;
  if (gap_list_.size() < opt_.max_listed_gaps) gap_list_.push_back({t_ns, dt_ns});
}

void TimingStats::add(std::int64_t t_ns, std::uint64_t seq) {
  if (frames_ == 0) {
    first_t_ = last_t_ = t_ns;
    last_seq_ = seq;
    frames_ = 1;
    return;
  }
  const std::int64_t dt = std::max<std::int64_t>(0, t_ns - last_t_);
  const std::uint64_t n = frames_;  // intervals so far + 1
  const double dt_s = ns_to_seconds(dt);
  const double d = dt_s - mean_;
  mean_ += d / static_cast<double>(n);
  m2_ += d * (dt_s - mean_);
  if (n == 1) {
    min_dt_ = max_dt_ = dt;
  } else {
    min_dt_ = std::min(min_dt_, dt);
    max_dt_ = std::max(max_dt_, dt);
  }
  if (reference_ns_ > 0) {
    count_gap(t_ns, dt);
  } else {
    // The reference is the mean of the first intervals; those intervals are judged once it is known.
    early_.push_back(dt);
    early_.push_back(t_ns);
    if (early_.size() / 2 >= opt_.reference_intervals) {
      std::int64_t sum = 0;
      for (std::size_t i = 0; i < early_.size(); i += 2) sum += early_[i];
      reference_ns_ = std::max<std::int64_t>(1, sum / static_cast<std::int64_t>(early_.size() / 2));
      for (std::size_t i = 0; i < early_.size(); i += 2) count_gap(early_[i + 1], early_[i]);
      early_.clear();
      early_.shrink_to_fit();
    }
  }
  if (seq > last_seq_ + 1) {
    ++seq_gaps_;
    dropped_ += seq - last_seq_ - 1;
  } else if (seq <= last_seq_) {
    ++resets_;
  }
  last_seq_ = seq;
  last_t_ = t_ns;
  ++frames_;
}

TimingSummary TimingStats::summary() const {
  TimingSummary s;
  s.frames = frames_;
  s.first_t_ns = first_t_;
  s.last_t_ns = last_t_;
  s.duration_s = dt_seconds(first_t_, last_t_);
  s.sequence_gaps = seq_gaps_;
  s.dropped_frames = dropped_;
  s.sequence_resets = resets_;
  s.gaps = gaps_;
  s.gap_list = gap_list_;
  if (frames_ < 2) return s;
  const auto intervals = static_cast<double>(frames_ - 1);
  s.rate_hz = s.duration_s > 0.0 ? intervals / s.duration_s : 0.0;
  s.interval_mean_s = mean_;
  s.interval_std_s = frames_ > 2 ? std::sqrt(m2_ / (intervals - 1.0)) : 0.0;
  s.interval_min_s = ns_to_seconds(min_dt_);
  s.interval_max_s = ns_to_seconds(max_dt_);
  std::int64_t ref = reference_ns_;
  if (ref == 0) {
    // Fewer intervals than reference_intervals: judge them against their own mean now.
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < early_.size(); i += 2) sum += early_[i];
    ref = std::max<std::int64_t>(1, sum / static_cast<std::int64_t>(early_.size() / 2));
    for (std::size_t i = 0; i < early_.size(); i += 2) {
      if (static_cast<double>(early_[i]) <= opt_.gap_factor * static_cast<double>(ref)) continue;
      ++s.gaps;
      if (s.gap_list.size() < opt_.max_listed_gaps) s.gap_list.push_back({early_[i + 1], early_[i]});
    }
  }
  s.reference_interval_s = ns_to_seconds(ref);
  s.gap_threshold_s = opt_.gap_factor * s.reference_interval_s;
  return s;
}

}  // namespace memsnav
