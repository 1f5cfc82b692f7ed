#pragma once
// Shared helpers of the simulator tests: the test-bed profiles, a quick simulator builder, statistics.
#include <cmath>
#include <cstddef>
#include <memory>
#include <numeric>
#include <vector>

#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/sim/testbed_sim.hpp"

namespace simtest {

inline const memsnav::sensor::TestBedConfig& testbed() {
  static const memsnav::sensor::TestBedConfig cfg = memsnav::io::load_testbed("testbed-2007");
  return cfg;
}
inline const memsnav::sensor::TestBedConfig& testbed_initial() {
  static const memsnav::sensor::TestBedConfig cfg = memsnav::io::load_testbed("testbed-2007-initial");
  return cfg;
}

inline memsnav::sim::SimConfig config(const memsnav::sim::ErrorSwitches& sw, std::uint64_t seed = 7) {
  memsnav::sim::SimConfig c;
  c.switches = sw;
  c.seed = seed;
  return c;
}

/// Run a simulator to the end (or n frames) and collect channel `ch` (counts) and all frames.
struct Run {
  std::vector<memsnav::Frame> frames;
  std::vector<memsnav::sim::TruthState> truth;
  std::vector<double> channel(std::size_t ch) const {
    std::vector<double> v;
    v.reserve(frames.size());
    for (const auto& f : frames) v.push_back(f.value[ch]);
    return v;
  }
};

inline Run run(const memsnav::sensor::TestBedConfig& cfg, std::shared_ptr<const memsnav::sim::Trajectory> tr,
               const memsnav::sim::SimConfig& sc, std::size_t n = 1u << 30) {
  memsnav::sim::TestBedSimulator sim(cfg, std::move(tr), sc);
  Run r;
  memsnav::Frame f;
  while (r.frames.size() < n && sim.next(f)) {
    r.frames.push_back(f);
    r.truth.push_back(sim.truth());
  }
  return r;
}

inline double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }
inline double variance(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}
inline double autocorr(const std::vector<double>& v, std::size_t lag) {
  const double m = mean(v);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    den += (v[i] - m) * (v[i] - m);
    if (i + lag < v.size()) num += (v[i] - m) * (v[i + lag] - m);
  }
  return num / den;
}

/// Non-overlapping Allan deviation of a rate series y at cluster size m (samples).
inline double adev(const std::vector<double>& y, std::size_t m) {
  const std::size_t K = y.size() / m;
  std::vector<double> avg(K);
  for (std::size_t k = 0; k < K; ++k) {
    double s = 0.0;
    for (std::size_t i = 0; i < m; ++i) s += y[k * m + i];
    avg[k] = s / static_cast<double>(m);
  }
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < K; ++k) s += (avg[k + 1] - avg[k]) * (avg[k + 1] - avg[k]);
  return std::sqrt(s / (2.0 * static_cast<double>(K - 1)));
}

/// Least-squares slope of log10(adev) against log10(m) over the given cluster sizes.
inline double adev_slope(const std::vector<double>& y, const std::vector<std::size_t>& ms) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(ms.size());
  for (std::size_t m : ms) {
    const double x = std::log10(static_cast<double>(m)), yy = std::log10(adev(y, m));
    sx += x;
    sy += yy;
    sxx += x * x;
    sxy += x * yy;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace simtest
