#pragma once
// The 3-D navigators on the 15-state ESKF (nav/eskf.hpp):
//   "ins"      free strapdown INS with its covariance; no zero-velocity updates (still periods signalled
//              by the caller through still_start/still_end are used); position fixes through fix().
//   "zupt-ins" the same filter with the zero-velocity detector (nav/zero_velocity.hpp) and a ZUPT+ZARU
//              update at every sample detected still: the foot-mounted configuration.
// Both start with the still-window alignment (NavConfig::align_s, nav/strapdown.hpp): roll and pitch
// from gravity, gyro bias from the mean rate ("ins"; "zupt-ins" starts from 0, NavConfig::align_gyro_bias), heading from a magnetometer when the samples carry one
// (then n is magnetic north-east-down), else NavInit::psi_nb (0: n x = initial forward). Until the window
// is complete the state is the initial one and still is true.
#include <cstdint>
#include <optional>

#include "memsnav/nav/eskf.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/rts_smoother.hpp"
#include "memsnav/nav/saturation.hpp"
#include "memsnav/nav/strapdown.hpp"
#include "memsnav/nav/zero_velocity.hpp"

namespace memsnav::nav {

inline constexpr AxisMask kImuAxes = kAccX | kAccY | kAccZ | kGyroX | kGyroY | kGyroZ;

class InsNavigator final : public Navigator {
 public:
  enum class Mode { free, zupt };
  /// Throws std::invalid_argument for a detector configuration the detector rejects (zupt mode).
  InsNavigator(const NavConfig& config, Mode mode);

  std::string_view name() const override { return mode_ == Mode::zupt ? "zupt-ins" : "ins"; }
  AxisMask required_axes() const override { return kImuAxes; }
  void reset(const NavInit& init) override;
  void push(const ImuSample& s) override;
  NavState state() const override;
  NavState state_without_covariance() const override;
  void still_start(std::int64_t t_ns) override;
  void still_end(std::int64_t t_ns) override;
  /// Opens the bias covariance to its initial sigmas at the next still period, so the biases are
  /// re-estimated there from scratch; returns true.
  bool recalibrate() override;
  /// Position fix through aiding::position_fix_update (lever arm, chi-square gate of AidingConfig), and
  /// its velocity through aiding::velocity_fix_update when it has one. Without a magnetometer heading,
  /// the first fix opens the heading (aiding::open_heading, AidingConfig::fix_heading_sigma_rad): n
  /// becomes the fixes' frame. Fixes during the alignment window are not used (the unit is at rest at
  /// its start). Returns true.
  bool fix(const PositionFix& f) override;
  /// NavConfig::smoother "rts": every propagation and update is kept (nav/rts_smoother.hpp).
  bool smooths() const override { return smoothing_; }
  std::vector<NavState> smoothed_track() const override;

  /// The filter state (nominal + 15x15 covariance).
  const ins::InsState& ins_state() const { return eskf_.state(); }
  /// The detector's output for the last sample (valid = false during alignment and in "ins" mode
  /// before the detector has a full window).
  const ZvDecision& detection() const { return det_; }
  bool aligned() const { return aligned_; }
  const ins::Alignment& alignment() const { return align_result_; }
  /// Zero-velocity updates applied since reset.
  std::size_t zupt_count() const { return zupts_; }
  /// Sum over those updates of |v_nb_n|^3 just before each, m^3/s^3 (the velocity each update met).
  double zupt_velocity_cubed_sum() const { return zupt_v3_; }

 private:
  void finish_alignment(const ImuSample& s);
  void still_update(const ImuSample& s);

  NavConfig cfg_;
  Mode mode_;
  NavInit init_;
  ins::InitialSigmas sigmas_;
  ins::Eskf eskf_;
  ins::Aligner aligner_;
  ins::Alignment align_result_;
  std::optional<ZeroVelocityDetector> detector_;
  bool smoothing_ = false;
  ins::RtsSmoother rts_;
  ZvDecision det_;
  bool aligned_ = false;
  bool fixes_seen_ = false;
  Eigen::Vector3d w_last_b_ = Eigen::Vector3d::Zero();  // rate of the last sample, for the lever-arm velocity
  saturation::ClipGuard clip_guard_;                     // clipped samples veto stance decisions
  double window_s_ = 0.0;                                // detector window, s
  bool window_gyro_bias_ = true;                        // initial gyro bias = alignment window mean (else 0)
  bool external_still_ = false;
  bool recalibrate_pending_ = false;
  bool still_ = true;
  std::int64_t t_ns_ = 0;
  std::size_t samples_ = 0, zupts_ = 0;
  double zupt_v3_ = 0.0;
};

}  // namespace memsnav::nav
