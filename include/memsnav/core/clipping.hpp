#pragma once
// How many samples of a recording were clipped (an ADC count at 0 or 2^bits - 1, or a channel a device
// flagged as saturated) and where. A clipped sample is not a measurement: one count of 1023 after the
// calibration moves the report's final position by metres. Every job that consumes samples keeps one of
// these, and its result (text and --json) says how many were clipped and where the first were.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "memsnav/core/sample.hpp"

namespace memsnav {

struct ClipSummary {
  std::size_t samples = 0;                   ///< samples (frames) with at least one clipped channel
  std::size_t total = 0;                     ///< samples seen
  std::vector<std::string> channels;         ///< channel names, in layout order
  std::vector<std::size_t> per_channel;      ///< clipped samples per channel (same order)
  /// The first clipped samples (at most kListed): 0-based sample index and time, ns.
  std::vector<std::size_t> first_index;
  std::vector<std::int64_t> first_t_ns;
  static constexpr std::size_t kListed = 10;

  bool any() const { return samples > 0; }
  /// "3 of 1200 samples clipped (acc_x_counts 3), first at t = 12.3 s (sample 76, counting from 1)"; "" when none.
  std::string describe() const;
};

/// Counts clipped frames of one layout. Pure accumulator (no I/O).
class ClipCounter {
 public:
  explicit ClipCounter(const Layout& layout);
  /// The same for named channels without a layout (an io::ChannelStream's selection, in its order).
  explicit ClipCounter(std::vector<std::string> channels);
  /// Frame number `index` (0-based) of the recording.
  void add(const Frame& f, std::size_t index);
  void add(const Frame& f) { add(f, summary_.total); }
  /// Sample number `index` (0-based) by its clip mask (bit c = channel c clipped) and its time, ns.
  void add_mask(std::uint32_t saturated, std::int64_t t_ns, std::size_t index);
  const ClipSummary& summary() const { return summary_; }

 private:
  ClipSummary summary_;
};

}  // namespace memsnav
