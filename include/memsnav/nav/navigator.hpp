#pragma once
// The navigator seam: every navigation method (the report's legacy pipeline, the planar strapdown,
// later filters with zero-velocity updates, step-and-heading) implements Navigator and is made by name,
// so `memsnav run --method`, `memsnav process --method` and `memsnav experiment --method` all offer
// every method at once. Pure: no I/O, no clock.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/imu_sample.hpp"

namespace memsnav::nav {

/// Navigation state, frames per docs/conventions.md: n = origin at the start, x initial forward,
/// y initial right, z down; b = body FRD.
struct NavState {
  std::int64_t t_ns = 0;                              ///< time of the last sample, ns
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();   ///< position, m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();   ///< velocity, m/s (legacy: body-axis velocity, see below)
  double psi_nb = 0.0;                                ///< heading, rad, clockwise positive seen from above
  std::optional<Eigen::Quaterniond> q_nb;             ///< 3-D attitude (navigators that estimate it)
  std::optional<Eigen::MatrixXd> P;                   ///< error covariance (filters), layout of the navigator
  bool still = false;                                 ///< inside a still period
  std::size_t samples = 0;                            ///< samples pushed since reset
};

/// Initial state and the calibration in force at reset.
struct NavInit {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_nb_n = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_nb_n = Eigen::Vector3d::Zero();  ///< m/s
  double psi_nb = 0.0;                               ///< rad, clockwise positive
  ImuCalibration calibration;                        ///< what the samples were corrected with
};

/// Configuration shared by the navigators (each reads what it needs).
struct NavConfig {
  FrontEnd front_end;            ///< ADC and sensitivities (legacy redoes the report's counts arithmetic)
  double threshold_mps2 = 0.0;   ///< legacy: |a| below this is zeroed, m/s^2 (report 5.2.4: 0.15); 0 = off
};

class Navigator {
 public:
  virtual ~Navigator() = default;
  /// Name in the factory ("legacy", "planar").
  virtual std::string_view name() const = 0;
  /// Axes the method needs, and whether it needs them as ADC counts/volts (legacy).
  virtual AxisMask required_axes() const = 0;
  virtual bool needs_counts() const { return false; }

  /// Start over from `init` (position, velocity, heading, calibration in force).
  virtual void reset(const NavInit& init) = 0;
  /// One sample; times must strictly increase (std::invalid_argument otherwise).
  virtual void push(const ImuSample& s) = 0;
  /// State after the samples pushed so far.
  virtual NavState state() const = 0;
  /// Heading in degrees, clockwise positive. Navigators that integrate in degrees (legacy) return their
  /// own value, so reports stay bit-identical to the report's arithmetic.
  virtual double heading_deg() const;

  /// Events. A still period starts/ends (the unit is known to be at rest between them).
  virtual void still_start(std::int64_t /*t_ns*/) {}
  virtual void still_end(std::int64_t /*t_ns*/) {}
  /// "Recalibrate now" (the report's suggested button). Returns true when the navigator re-estimates
  /// its biases itself; false when the caller must run a calibration and reset() with the new one
  /// (legacy and planar: the run's gyro-then-accelerometer calibration, report 5.3).
  virtual bool recalibrate() { return false; }
};

/// A navigator by name; nullptr when the name is unknown (see navigator_names()).
std::unique_ptr<Navigator> make_navigator(std::string_view name, const NavConfig& config);

struct NavigatorInfo {
  std::string name;
  std::string description;  ///< one line
};
/// Every registered navigator, in the order shown to users.
const std::vector<NavigatorInfo>& navigators();
std::vector<std::string> navigator_names();
/// "legacy, planar": for error messages.
std::string navigator_list();

}  // namespace memsnav::nav
