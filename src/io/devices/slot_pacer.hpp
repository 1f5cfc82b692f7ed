#pragma once
// Frame slots on the steady clock for sources that sample on demand (single-shot ADC conversions,
// IIO raw reads): slot k is due at t0 + k / rate. A consumer that falls behind by whole periods loses
// those slots, which the source counts as dropped frames.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>

#include "memsnav/core/source.hpp"

namespace memsnav::io::devices {

inline std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class SlotPacer {
 public:
  /// rate_hz > 0: slots per second.
  explicit SlotPacer(double rate_hz) : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {}
  /// Wait for the next slot, at most `timeout`. True: sample now (its slot number is slot()); false:
  /// timeout (counted in stats.timeouts). Missed slots are added to stats.dropped_frames / sequence_gaps.
  bool wait(std::chrono::nanoseconds timeout, SourceStats& stats) {
    const std::int64_t now = steady_now_ns();
    if (!started_) {
      started_ = true;
      t0_ns_ = now;
    }
    const std::int64_t due = t0_ns_ + static_cast<std::int64_t>(slot_) * period_ns_;
    if (due > now) {
      if (due - now > timeout.count()) {
        std::this_thread::sleep_for(timeout);
        ++stats.timeouts;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    } else if (now - due >= period_ns_) {
      const auto missed = static_cast<std::uint64_t>((now - due) / period_ns_);
      slot_ += missed;
      stats.dropped_frames += missed;
      ++stats.sequence_gaps;
    }
    return true;
  }
  /// The slot of the frame being sampled.
  std::uint64_t slot() const { return slot_; }
  /// After sampling: on to the next slot.
  void advance() { ++slot_; }

 private:
  std::int64_t period_ns_;
  bool started_ = false;
  std::int64_t t0_ns_ = 0;
  std::uint64_t slot_ = 0;
};

}  // namespace memsnav::io::devices
