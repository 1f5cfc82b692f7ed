#pragma once
// Zero-velocity (stance) detectors: pure, causal, one sample at a time, on any subset of axes.
//
// Each detector keeps the last W samples (DetectorConfig::window) and computes a dimensionless
// statistic T over that trailing window, normalised by the per-sample noise sigmas sigma_a (m/s^2) and
// sigma_w (rad/s) (DetectorConfig, or ImuNoise density * sqrt(rate) when 0). Sums run over the present
// axes only, so the planar unit (acc x, y and gyro z) uses the same code:
//   shoe : T = 1/W sum_k [ |a_k - g a_bar/|a_bar||^2 / sigma_a^2 + |w_k|^2 / sigma_w^2 ]
//          (the GLRT of Skog et al. 2010; with fewer than three acc axes the gravity direction is not
//          observable and the acc term becomes |a_k - a_bar|^2, the GLRT with an unknown constant force)
//   ared : T = 1/W sum_k |w_k|^2 / sigma_w^2                                 (angular-rate energy)
//   amv  : T = 1/W sum_k |a_k - a_bar|^2 / sigma_a^2                         (acc moving variance)
//   mag  : T = 1/W sum_k (|a_k| - g)^2 / sigma_a^2      (acc magnitude; with fewer than three acc axes
//          g is replaced by the window mean of |a_k|)
//   adaptive : the shoe statistic against a threshold that follows the gait (see Adaptive below).
// A sample is still when T < threshold (hysteresis and minimum stance duration below).
//
// Latency: the decision returned by push(s) is for s itself and uses samples s-W+1 .. s, i.e. no sample
// of the future. Relative to a centred (non-causal) window the stance onset is seen (W-1)/2 samples
// late and its end (W-1)/2 samples early, which is the safe side for a zero-velocity update. With
// min_still_s > 0 a stance is declared only after it has lasted that long (that much extra latency at
// its start, none at its end).
//
// Adaptive (why): a fixed SHOE threshold that is right for slow walking misses most of the short,
// vibrating stances of running, and the right value for running declares mid-swing still on slow walks
// (pyshoe's optimal threshold spans 5e5 .. 1e9 over these 28 trials). What is stable across gaits is
// the shape of the statistic over one gait cycle: a floor at stance and a peak at swing several decades
// higher. The adaptive detector therefore tracks, in log10 T, the minimum L and maximum U over the last
// adaptive_horizon_s (about two gait cycles; sliding min/max with monotone deques, O(1) per sample) and
// puts the threshold at L + threshold * (U - L) (DetectorConfig::threshold is that fraction for this kind),
// clamped to [threshold_floor, threshold_ceiling]
// (standing still: U - L collapses and the floor keeps everything still; no stance in the horizon, e.g.
// shuffling: the ceiling stops mid-swing from being called still). Hysteresis (leave stance only above
// threshold * hysteresis) stops chattering at the stance edges. During the first horizon after reset
// the threshold is the floor (no gait cycle seen yet).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav {

enum class DetectorKind { shoe, ared, amv, mag, adaptive };

/// "shoe" | "ared" | "amv" | "mag" | "adaptive"; throws std::invalid_argument naming the valid kinds.
DetectorKind parse_detector_kind(std::string_view name);
std::string_view detector_kind_name(DetectorKind k);
/// The kind's documented default threshold (dimensionless, statistic units above; for adaptive the
/// fraction of the log range, see Adaptive).
double default_detector_threshold(DetectorKind k);

/// Output for one sample.
struct ZvDecision {
  std::int64_t t_ns = 0;
  double statistic = 0.0;   ///< T (dimensionless); 0 until the window is full
  double threshold = 0.0;   ///< threshold in force for this sample (statistic units)
  bool still = false;       ///< the decision
  bool valid = false;       ///< false until W samples have been seen (then still is false)
};

class ZeroVelocityDetector {
 public:
  /// rate_hz (> 0): for the noise sigmas from densities and the adaptive horizon. axes: the axes to use
  /// (intersected with each sample's present mask). Throws std::invalid_argument for a bad kind, a window
  /// < 2, a rate <= 0, non-positive sigmas, or axes with neither accelerometer nor gyro.
  ZeroVelocityDetector(const DetectorConfig& config, const ImuNoise& noise, double gravity_mps2, double rate_hz,
                       AxisMask axes);

  /// One sample (times increasing); returns the decision for it.
  ZvDecision push(const ImuSample& s);
  void reset();

  DetectorKind kind() const { return kind_; }
  std::size_t window() const { return window_; }
  double sigma_a_mps2() const { return sigma_a_; }
  double sigma_w_radps() const { return sigma_w_; }
  /// The most recent decision.
  const ZvDecision& last() const { return last_; }

 private:
  double statistic() const;
  double adaptive_threshold(double t);

  DetectorKind kind_;
  std::size_t window_;
  double threshold_;
  double gravity_;
  double sigma_a_, sigma_w_;
  double min_still_s_;
  double hysteresis_;
  double floor_, ceiling_, fraction_;
  std::size_t horizon_;
  AxisMask axes_;
  // Ring buffer of the last W samples (acc, gyro), with their present-axis masks applied.
  std::vector<Eigen::Vector3d> acc_, gyro_;
  std::size_t head_ = 0, count_ = 0;
  bool acc3_ = false;
  bool have_acc_ = false, have_gyro_ = false;
  // Adaptive: sliding min/max of log10 T over the horizon (index, value) and the sample counter.
  std::deque<std::pair<std::size_t, double>> min_q_, max_q_;
  std::size_t n_ = 0;
  // Stance state (hysteresis, minimum duration).
  bool in_stance_ = false;
  std::int64_t below_since_ns_ = 0;
  bool below_ = false;
  ZvDecision last_;
};

/// Every sample of a recording through one detector (for plots and stance fractions).
std::vector<ZvDecision> detect_zero_velocity(const std::vector<ImuSample>& samples, const DetectorConfig& config,
                                             const ImuNoise& noise, double gravity_mps2, double rate_hz,
                                             AxisMask axes);

}  // namespace memsnav::nav
