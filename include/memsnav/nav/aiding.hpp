#pragma once
// Aiding updates for the 15-state INS (nav/ins.hpp): each is a pure function of the current state and
// one measurement that returns the linearised ins::Update (residual, Jacobian, noise) for
// ins::apply_update, or nullopt when the measurement is gated out. Nothing here runs a Kalman update
// itself: the navigator calls apply_update, so every source shares the one Joseph-form update.
//
// Error convention (ins.hpp): p_true = p_est + dp, R_nb_true = (I + [dtheta x]) R_nb_est, dtheta in n.
// Gating order: input checks, then the source's own physical gate (magnetic field norm and dip), then
// the innovation gate NIS = r' (H P H' + R)^-1 r <= AidingConfig::gate_chi2 (0 = off). Models,
// Jacobians and defaults: docs/nav_aiding.md.
#include <cstdint>
#include <optional>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "memsnav/nav/ins.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav::aiding {

/// Why an aiding measurement was not turned into an update.
enum class Gate {
  accepted,     ///< an update was returned
  bad_input,    ///< non-finite value, sigma <= 0, zero-length field ...
  geometry,     ///< the model is singular here (range ~0 to the beacon, horizontal field ~0, heading at +-90 deg pitch)
  field_norm,   ///< |m_b| differs from the reference norm by more than mag_norm_tolerance (fraction)
  field_dip,    ///< dip angle differs from the reference dip by more than mag_dip_tolerance_rad
  chi2,         ///< NIS above AidingConfig::gate_chi2
};
/// "accepted", "bad_input", "geometry", "field_norm", "field_dip", "chi2".
std::string_view to_string(Gate g);

/// What the gate decided and on what figures; filled whenever a Verdict pointer is passed.
struct Verdict {
  Gate gate = Gate::accepted;
  double nis = 0.0;          ///< normalised innovation squared (0 when not reached), dimensionless
  double norm_ratio = 0.0;   ///< magnetometer: |m_b| / reference norm (0 when not reached)
  double dip_error_rad = 0.0;///< magnetometer: measured dip - reference dip, rad
};

/// Heading (yaw) of q_nb, rad, clockwise positive seen from above, in (-pi, pi]: the ZYX Euler yaw
/// atan2(R_nb(1,0), R_nb(0,0)) of docs/conventions.md.
double heading_of(const Eigen::Quaterniond& q_nb);
/// Jacobian of heading_of with respect to the attitude error dtheta (rad/rad, 1x3):
/// [-R00 R20 / d, -R10 R20 / d, 1] with d = R00^2 + R10^2 (singular at +-90 deg pitch, d -> 0).
Eigen::RowVector3d heading_jacobian(const Eigen::Quaterniond& q_nb);
/// a - b wrapped into (-pi, pi], rad.
double wrap_angle(double a_minus_b_rad);

/// Position fix (GNSS antenna, a surveyed point touched by the unit): z = p_fix (m, n); model
/// h = p_nb_n + R_nb * lever_arm_b, Jacobian H = [I3, 0, -[(R_nb l) x], 0, 0]; R = diag(sigma_m^2).
/// Gated out: bad_input (non-finite, sigma <= 0), chi2.
std::optional<ins::Update> position_fix_update(const ins::InsState& x, const PositionFix& fix,
                                               const AidingConfig& cfg, Verdict* verdict = nullptr);

/// A surveyed landmark (a door, a stair landing) the unit is known to be at: a position fix with the
/// landmark's own survey sigma (m, 1-sigma, the same on every axis).
struct Landmark {
  Eigen::Vector3d p_n = Eigen::Vector3d::Zero();          ///< surveyed position, m, n
  double sigma_m = 0.5;                                   ///< survey + "being there" uncertainty, m
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  ///< touching point relative to the IMU, body, m
};
std::optional<ins::Update> landmark_update(const ins::InsState& x, const Landmark& lm,
                                           const AidingConfig& cfg, Verdict* verdict = nullptr);

/// Range to a beacon at a known position (UWB, radio): z = range_m; h = |p_nb_n + R_nb l - p_beacon|,
/// H = [u', 0, -u' [(R_nb l) x], 0, 0] with u the unit vector beacon -> antenna; R = sigma_m^2.
/// Gated out: bad_input, geometry (predicted range below 1 mm), chi2.
struct RangeMeasurement {
  Eigen::Vector3d beacon_p_n = Eigen::Vector3d::Zero();   ///< m, n
  double range_m = 0.0;                                   ///< measured range, m
  double sigma_m = 0.1;                                   ///< 1-sigma, m
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();  ///< antenna relative to the IMU, body, m
};
std::optional<ins::Update> range_update(const ins::InsState& x, const RangeMeasurement& meas,
                                        const AidingConfig& cfg, Verdict* verdict = nullptr);

/// The local magnetic field as seen in n at a moment known to be clean (start of the walk, away from
/// steel): norm (T), dip (rad, positive when the field points below the horizon, z down) and the
/// azimuth of its horizontal part in n (rad, clockwise from n-x). n is not north-aligned
/// (docs/conventions.md), so the azimuth is what ties the magnetometer to n.
struct MagReference {
  double norm_T = 0.0;
  double dip_rad = 0.0;
  double azimuth_n_rad = 0.0;
};
/// The reference from one (averaged) body-frame field m_b (T) and the attitude q_nb at that moment.
/// Throws std::invalid_argument when |m_b| is zero or not finite or the field is vertical.
MagReference capture_mag_reference(const Eigen::Quaterniond& q_nb, const Eigen::Vector3d& m_b);
/// Dip (rad, positive below the horizon) of m_b resolved with q_nb (needs roll and pitch only).
double mag_dip(const Eigen::Quaterniond& q_nb, const Eigen::Vector3d& m_b);

/// Magnetometer heading: the field resolved in n with the estimated attitude, m_n = R_nb m_b, should
/// have the reference azimuth; r = wrap(azimuth_n - atan2(m_n.y, m_n.x)) (rad; equal to psi_mag -
/// psi_est with psi_mag from the tilt-compensated field), H_att = -g [m_n x] with
/// g = [-m_n.y, m_n.x, 0] / (m_n.x^2 + m_n.y^2) (z column 1; x/y columns couple tilt errors through the
/// vertical field), R = mag_sigma_rad^2. Gated out: bad_input, field_norm, field_dip, geometry
/// (horizontal field below 5 % of the norm), chi2.
std::optional<ins::Update> magnetometer_heading_update(const ins::InsState& x, const Eigen::Vector3d& m_b,
                                                       const MagReference& ref, const AidingConfig& cfg,
                                                       Verdict* verdict = nullptr);

/// Heading hold while still: the heading captured when the still period began (psi_hold_rad, rad,
/// clockwise) is measured again; R = heading_hold_sigma_rad^2. The caller applies it only inside a
/// still period (the unit cannot turn while at rest, so this bounds the yaw drift a ZARU leaves).
/// Gated out: bad_input, geometry (pitch near +-90 deg), chi2.
std::optional<ins::Update> heading_hold_update(const ins::InsState& x, double psi_hold_rad,
                                               const AidingConfig& cfg, Verdict* verdict = nullptr);

/// The innovation gate alone, for updates built elsewhere (zupt, zaru): true when cfg.gate_chi2 is 0 or
/// NIS <= gate_chi2. Fills verdict->nis and verdict->gate.
bool passes_gate(const ins::InsState& x, const ins::Update& u, const AidingConfig& cfg,
                 Verdict* verdict = nullptr);

}  // namespace memsnav::nav::aiding
