#include "memsnav/nav/zupt_tuning.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "memsnav/nav/ins_navigator.hpp"

namespace memsnav::nav {

namespace {
constexpr double kDefaultFloor = 562.341325190349;  // 10^2.75: below it even a standing foot is refused
constexpr double kDefaultCeiling = 1.0e7;           // above it mid-swing of a slow walk is called still
}  // namespace

std::vector<double> auto_threshold_grid(const DetectorConfig& config) {
  const double lo = config.threshold_floor > 0.0 ? config.threshold_floor : kDefaultFloor;
  const double hi = config.threshold_ceiling > 0.0 ? config.threshold_ceiling : kDefaultCeiling;
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi)))
    throw std::invalid_argument("detector auto: threshold_floor must be > 0 and below threshold_ceiling");
  const double l0 = std::log10(lo), l1 = std::log10(hi);
  const auto steps = static_cast<std::size_t>(std::ceil((l1 - l0) * kAutoStepsPerDecade - 1e-9));
  std::vector<double> grid;
  grid.reserve(steps + 1);
  for (std::size_t i = 0; i < steps; ++i)
    grid.push_back(std::pow(10.0, l0 + static_cast<double>(i) / kAutoStepsPerDecade));
  grid.push_back(hi);
  return grid;
}

ThresholdChoice choose_zupt_threshold(const std::vector<ImuSample>& samples, const NavConfig& config,
                                      const NavInit& init,
                                      const std::function<void(std::size_t, std::size_t)>& progress) {
  ThresholdChoice out;
  const std::vector<double> grid = auto_threshold_grid(config.detector);
  NavConfig c = config;
  c.detector.kind = "shoe";
  c.smoother = "none";  // the residual is the forward filter's; only the final run is smoothed
  double best = std::numeric_limits<double>::infinity();
  out.threshold = grid.back();
  for (std::size_t i = 0; i < grid.size(); ++i) {
    c.detector.threshold = grid[i];
    InsNavigator n(c, InsNavigator::Mode::zupt);
    n.reset(init);
    for (const ImuSample& s : samples) n.push(s);
    ThresholdCandidate k;
    k.threshold = grid[i];
    k.zupts = n.zupt_count();
    k.residual_mps = k.zupts > 0 ? std::cbrt(n.zupt_velocity_cubed_sum() / static_cast<double>(k.zupts))
                                 : std::numeric_limits<double>::infinity();
    if (k.residual_mps < best) {
      best = k.residual_mps;
      out.threshold = k.threshold;
    }
    out.candidates.push_back(k);
    if (progress) progress(i + 1, grid.size());
  }
  return out;
}

}  // namespace memsnav::nav
