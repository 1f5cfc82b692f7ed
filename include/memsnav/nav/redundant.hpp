#pragma once
// Redundant sensors and filtering for faster-sampled data, as the 2007 report proposed (section 7:
// several sensors per axis that outvote noise spikes; faster sampling so that filtering becomes
// possible). Pure: value types, no I/O.
//
// Fusion per axis of N readings (N >= 1):
//   median : the median (mean of the middle two for even N); a spike on fewer than half the units
//            cannot move it beyond the spread of the good ones.
//   vote   : the largest group of readings that agree within `tolerance` of one of them; with a
//            strict majority (> N/2) its mean is used and the rest are flagged as spikes; without one
//            the median is used and `majority` is false.
// Clipped readings (ImuSample::acc_clipped / gyro_clipped) do not vote.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <Eigen/Core>

#include "memsnav/nav/imu_sample.hpp"

namespace memsnav::nav::redundant {

enum class Fusion { median, vote };
/// "median" / "vote"; parse throws std::invalid_argument naming the accepted values.
std::string_view to_string(Fusion f);
Fusion parse_fusion(std::string_view name);

/// Median of the values (unit of the input). Throws std::invalid_argument when empty.
double median(std::span<const double> values);

/// One fused axis.
struct Fused {
  double value = 0.0;           ///< unit of the input
  std::size_t used = 0;         ///< readings that went into value
  std::uint32_t rejected = 0;   ///< bit i set: reading i was outvoted (a spike) or clipped
  bool majority = true;         ///< vote: a strict majority agreed (median: always true)
};
/// Majority vote within tolerance (>= 0, unit of the input). At most 32 readings.
Fused vote(std::span<const double> values, double tolerance);
/// Median fusion with the same report: readings farther than tolerance from the median are flagged
/// (they do not change the value). tolerance <= 0 flags none.
Fused median_fused(std::span<const double> values, double tolerance);

struct RedundantConfig {
  Fusion method = Fusion::vote;
  double acc_tolerance_mps2 = 0.5;    ///< readings of one axis closer than this agree, m/s^2
  double gyro_tolerance_radps = 0.05; ///< rad/s
};

/// Per-axis spike counts over a run (for the report of a redundant recording).
struct FusionStats {
  std::size_t samples = 0;
  std::array<std::size_t, 6> rejected{};   ///< per axis (acc x,y,z, gyro x,y,z): readings rejected
  std::array<std::size_t, 6> no_majority{};///< vote without a strict majority
};

/// N simultaneous samples of N units on the same body axes (same t_ns) fused into one: f_ib_b and w_ib_b
/// per axis, clipped readings excluded (the fused axis is clipped only when every unit clipped);
/// present = the axes every unit carries; t_ns, temperature and m_b of units[0]. Updates stats when
/// given. Throws std::invalid_argument when units is empty, has more than 32 entries or times differ.
ImuSample fuse(std::span<const ImuSample> units, const RedundantConfig& cfg, FusionStats* stats = nullptr);

/// Second-order section y = (b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2), a0 normalised to 1.
struct BiquadCoefficients {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};
/// Butterworth low-pass (Q = 1/sqrt(2)) by the bilinear transform with the cutoff pre-warped, so the
/// -3 dB point is exactly cutoff_hz; unity gain at DC. Throws std::invalid_argument unless
/// 0 < cutoff_hz < rate_hz / 2.
BiquadCoefficients butterworth_lowpass(double cutoff_hz, double rate_hz);
/// |H(f)| of the section at frequency f_hz for sample rate rate_hz (dimensionless).
double gain(const BiquadCoefficients& c, double f_hz, double rate_hz);

/// Direct form II transposed; the first sample initialises the state to its steady state, so a
/// constant input (gravity, a bias) passes without a start transient.
class Biquad {
 public:
  explicit Biquad(const BiquadCoefficients& c) : c_(c) {}
  double step(double x);
  void reset() { primed_ = false; }

 private:
  BiquadCoefficients c_;
  double s1_ = 0.0, s2_ = 0.0;
  bool primed_ = false;
};

/// Low-pass of the specific force and angular rate of a stream of samples (six sections); the other
/// fields pass through. Designed for the nominal rate; meant for data sampled well above the motion
/// bandwidth, before decimation or a detector.
class ImuLowPass {
 public:
  ImuLowPass(double cutoff_hz, double rate_hz);
  ImuSample step(const ImuSample& s);

 private:
  std::array<Biquad, 6> f_;
};

}  // namespace memsnav::nav::redundant
