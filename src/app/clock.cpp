#include "clock.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

#include <fmt/format.h>

#include "memsnav/core/error.hpp"

namespace memsnav::app::detail {

namespace {
std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
}  // namespace

Pieces cut_at_gaps(const io::Series& s) {
  Pieces p;
  const std::size_t n = s.values.size();
  if (s.rate_hz > 0.0 || s.t_s.empty()) {
    p.ranges.push_back({0, n});
    p.rate_hz = s.rate_hz;
    p.rate_note = s.rate_note;
    return p;
  }
  if (n < 3) throw InputError(s.file, 0, s.time_column, "fewer than 3 rows: no sample interval");
  std::size_t begin = 0;
  double duration = 0.0;
  std::size_t intervals = 0;
  std::vector<double> steps;  // within pieces, for the burstiness note
  steps.reserve(n - 1);
  const auto close = [&](std::size_t end) {
    p.ranges.push_back({begin, end});
    if (end - begin > 1) {
      duration += s.t_s[end - 1] - s.t_s[begin];
      intervals += end - begin - 1;
    }
  };
  // Gaps are the time-axis check's (the one clock rule of the reader).
  std::size_t next_gap = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = s.t_s[i] - s.t_s[i - 1];
    if (next_gap < s.gap_before.size() && s.gap_before[next_gap] == i) {
      ++next_gap;
      p.gaps.push_back({s.t_s[i], dt, s.t_line[i]});
      close(i);
      begin = i;
    } else {
      steps.push_back(dt);
    }
  }
  close(n);
  if (intervals == 0 || !(duration > 0.0))
    throw InputError(s.file, 0, s.time_column, "no two consecutive samples without a gap: no sample interval");
  const double mean = duration / static_cast<double>(intervals);
  p.rate_hz = 1.0 / mean;
  // Same figure as (n-1)/span when there is no gap.
  if (p.gaps.empty()) p.rate_hz = static_cast<double>(n - 1) / (s.t_s.back() - s.t_s.front());
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  p.rate_note = "rate " + fmt(p.rate_hz, 4) + " Hz from the mean interval " + fmt(mean * 1e3, 3) + " ms of column " +
                s.time_column;
  if (!p.gaps.empty())
    p.rate_note += " within " + std::to_string(p.ranges.size()) + " pieces (" + std::to_string(p.gaps.size()) +
                   " gap(s) longer than " + fmt(s.gap_threshold_s, 6) + " s)";
  if (std::fabs(median - mean) > 0.2 * mean)
    p.rate_note += " (timestamps are bursty: median interval " + fmt(median * 1e3, 3) +
                   " ms; samples are treated as uniformly spaced at the mean rate)";
  return p;
}

spectral::PsdResult pooled_welch(const std::vector<double>& x, const detail::Pieces& pieces, double rate_hz,
                                 const spectral::WelchOptions& wo, std::size_t& used, std::vector<std::string>& notes) {
  spectral::PsdResult sum;
  used = 0;
  std::size_t dropped = 0, dropped_samples = 0;
  for (const auto& [b, e] : pieces.ranges) {
    if (e - b < wo.segment_length) {
      ++dropped;
      dropped_samples += e - b;
      continue;
    }
    auto part = spectral::welch_psd(std::span<const double>(x.data() + b, e - b), rate_hz, wo);
    used += e - b;
    if (sum.segments == 0) {
      sum = std::move(part);
      continue;
    }
    const double w0 = static_cast<double>(sum.segments), w1 = static_cast<double>(part.segments);
    for (std::size_t i = 0; i < sum.psd.size(); ++i) sum.psd[i] = (sum.psd[i] * w0 + part.psd[i] * w1) / (w0 + w1);
    sum.segments += part.segments;
  }
  if (dropped > 0)
    notes.push_back(fmt::format("{} piece(s) between gaps shorter than one segment ({} samples): {} samples not used",
                                dropped, wo.segment_length, dropped_samples));
  return sum;
}

}  // namespace memsnav::app::detail
