#pragma once
// Offline choice of the zero-velocity threshold for one recording (detector kind "auto").
//
// Why: the SHOE threshold that is right for a trial spans three decades over PyShoe's 28 VICON trials
// (slow shuffling wants 1e3, running 1e6 in this project's statistic units), and no causal rule found
// so far picks it from the signal alone (docs/nav_ins.md). With the whole recording at hand the filter
// can judge each threshold itself: a zero-velocity update meets the velocity the inertial solution has
// reached, and that velocity is small only when the updates are where the foot really rests. Too low a
// threshold leaves stances out and the velocity drifts through long "swings"; too high a threshold
// declares moving samples still and meets the foot's real velocity. The threshold chosen is the one
// whose updates meet the smallest velocity in the cubic mean, r = (mean over zero-velocity samples of
// |v_nb_n|^3)^(1/3): the cube weights the few large residuals (a missed stance, an update during a
// swing) that decide the track, where the plain mean is swamped by the many quiet stance samples.
//
// No ground truth is used. This is not a causal detector: a unit in the field runs "adaptive" (a bank
// of causal filters switching to the best-so-far threshold was tried and fails early in each trial,
// docs/nav_ins.md).
#include <cstddef>
#include <functional>
#include <vector>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav {

/// The detector kind that asks for the offline choice (DetectorConfig::kind).
inline constexpr const char* kAutoDetector = "auto";

/// Candidate thresholds (SHOE statistic units, dimensionless): kAutoStepsPerDecade per decade from
/// config.threshold_floor to config.threshold_ceiling inclusive (0 = the documented defaults 10^2.75
/// and 10^7). Throws std::invalid_argument unless 0 < floor < ceiling.
inline constexpr int kAutoStepsPerDecade = 8;
std::vector<double> auto_threshold_grid(const DetectorConfig& config);

struct ThresholdCandidate {
  double threshold = 0.0;    ///< SHOE threshold (statistic units)
  std::size_t zupts = 0;     ///< zero-velocity updates it gave
  double residual_mps = 0.0; ///< cubic-mean velocity met by those updates, m/s (infinity with none)
};

struct ThresholdChoice {
  double threshold = 0.0;                    ///< the chosen SHOE threshold (statistic units)
  std::vector<ThresholdCandidate> candidates;///< every threshold tried, in grid order
};

/// Runs the zupt-ins filter (config with detector kind "shoe") over samples once per candidate of
/// auto_threshold_grid(config.detector), from init, and returns the candidate with the smallest
/// residual (ties: the lower threshold); when no candidate gives an update, the ceiling. progress, when
/// set, is called after each candidate with (done, total). Throws std::invalid_argument for a bad
/// configuration or samples whose times do not increase (as InsNavigator::push).
ThresholdChoice choose_zupt_threshold(const std::vector<ImuSample>& samples, const NavConfig& config,
                                      const NavInit& init,
                                      const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace memsnav::nav
