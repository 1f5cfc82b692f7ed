#pragma once
// Time is an integer number of nanoseconds in every sample (t_ns); durations in arithmetic are double
// seconds. Integer time keeps ordering and duplicates exact, which the bad-input checks rely on.
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace memsnav {

inline constexpr std::int64_t kNsPerS = 1'000'000'000;

/// Seconds (double) -> nanoseconds, rounded to nearest. Throws std::invalid_argument for NaN/inf or
/// values beyond +-9.2e9 s.
inline std::int64_t seconds_to_ns(double t_s) {
  if (!std::isfinite(t_s) || std::fabs(t_s) > 9.2e9) throw std::invalid_argument("time is not finite");
  return static_cast<std::int64_t>(std::llround(t_s * 1e9));
}
/// Nanoseconds -> seconds.
constexpr double ns_to_seconds(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }
/// Interval b - a in seconds.
constexpr double dt_seconds(std::int64_t a_ns, std::int64_t b_ns) { return ns_to_seconds(b_ns - a_ns); }

}  // namespace memsnav
