#include "memsnav/nav/aiding.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace memsnav::nav::aiding {

namespace {

// Below this the horizontal projection of body x (heading) or of the field is too short to define an
// azimuth: |cos(pitch)| < 1e-3 is within 0.06 deg of vertical.
constexpr double kMinHorizontal = 1e-3;
// Horizontal field below this fraction of the norm (|dip| > ~87 deg) gives no usable heading.
constexpr double kMinFieldHorizontalFraction = 0.05;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::optional<ins::Update> reject(Verdict* verdict, Gate g) {
  if (verdict != nullptr) verdict->gate = g;
  return std::nullopt;
}

std::optional<ins::Update> gate(const ins::InsState& x, ins::Update u, const AidingConfig& cfg, Verdict* verdict) {
  if (!passes_gate(x, u, cfg, verdict)) return std::nullopt;
  return u;
}

// Heading measurement rows: residual z - heading_of(q), wrapped, Jacobian on the attitude columns.
std::optional<ins::Update> heading_update(const ins::InsState& x, double z_rad, double sigma_rad,
                                          std::string_view name, const AidingConfig& cfg, Verdict* verdict) {
  const Eigen::Matrix3d R = x.q_nb.toRotationMatrix();
  if (std::hypot(R(0, 0), R(1, 0)) < kMinHorizontal) return reject(verdict, Gate::geometry);
  ins::Update u;
  u.m = 1;
  u.name = name;
  u.r(0) = wrap_angle(z_rad - heading_of(x.q_nb));
  u.H.block<1, 3>(0, ins::kAtt) = heading_jacobian(x.q_nb);
  u.R(0, 0) = sigma_rad * sigma_rad;
  return gate(x, u, cfg, verdict);
}

}  // namespace

std::string_view to_string(Gate g) {
  switch (g) {
    case Gate::accepted: return "accepted";
    case Gate::bad_input: return "bad_input";
    case Gate::geometry: return "geometry";
    case Gate::field_norm: return "field_norm";
    case Gate::field_dip: return "field_dip";
    case Gate::chi2: return "chi2";
  }
  return "unknown";
}

double wrap_angle(double a_minus_b_rad) {
  double a = std::remainder(a_minus_b_rad, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

double heading_of(const Eigen::Quaterniond& q_nb) {
  const Eigen::Matrix3d R = q_nb.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::RowVector3d heading_jacobian(const Eigen::Quaterniond& q_nb) {
  // psi = atan2(R10, R00) with R -> (I + [dtheta x]) R: dR00 = dth_y R20 - dth_z R10,
  // dR10 = dth_z R00 - dth_x R20, so dpsi = (R00 dR10 - R10 dR00) / (R00^2 + R10^2).
  const Eigen::Matrix3d R = q_nb.toRotationMatrix();
  const double d = R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0);
  return {-R(0, 0) * R(2, 0) / d, -R(1, 0) * R(2, 0) / d, 1.0};
}

bool passes_gate(const ins::InsState& x, const ins::Update& u, const AidingConfig& cfg, Verdict* verdict) {
  const double v = ins::nis(x, u);
  if (verdict != nullptr) {
    verdict->nis = v;
    verdict->gate = Gate::accepted;
  }
  if (cfg.gate_chi2 > 0.0 && !(v <= cfg.gate_chi2)) {
    if (verdict != nullptr) verdict->gate = Gate::chi2;
    return false;
  }
  return true;
}

std::optional<ins::Update> position_fix_update(const ins::InsState& x, const PositionFix& fix,
                                               const AidingConfig& cfg, Verdict* verdict) {
  if (verdict != nullptr) *verdict = Verdict{};
  if (!finite(fix.p_nb_n) || !finite(fix.lever_arm_b) || !finite(fix.sigma_m) || (fix.sigma_m.array() <= 0.0).any())
    return reject(verdict, Gate::bad_input);
  const Eigen::Vector3d l_n = x.q_nb * fix.lever_arm_b;
  ins::Update u;
  u.m = 3;
  u.name = "position";
  u.r.head<3>() = fix.p_nb_n - (x.p_nb_n + l_n);
  u.H.block<3, 3>(0, ins::kPos).setIdentity();
  // (I + [dtheta x]) R l = R l + dtheta x (R l) = R l - [(R l) x] dtheta.
  u.H.block<3, 3>(0, ins::kAtt) = -ins::skew(l_n);
  u.R.topLeftCorner<3, 3>() = fix.sigma_m.array().square().matrix().asDiagonal();
  return gate(x, u, cfg, verdict);
}

std::optional<ins::Update> landmark_update(const ins::InsState& x, const Landmark& lm, const AidingConfig& cfg,
                                           Verdict* verdict) {
  PositionFix f;
  f.t_ns = x.t_ns;
  f.p_nb_n = lm.p_n;
  f.sigma_m = Eigen::Vector3d::Constant(lm.sigma_m);
  f.lever_arm_b = lm.lever_arm_b;
  auto u = position_fix_update(x, f, cfg, verdict);
  if (u) u->name = "landmark";
  return u;
}

std::optional<ins::Update> range_update(const ins::InsState& x, const RangeMeasurement& meas,
                                        const AidingConfig& cfg, Verdict* verdict) {
  if (verdict != nullptr) *verdict = Verdict{};
  if (!finite(meas.beacon_p_n) || !finite(meas.lever_arm_b) || !std::isfinite(meas.range_m) || meas.range_m < 0.0 ||
      !std::isfinite(meas.sigma_m) || meas.sigma_m <= 0.0)
    return reject(verdict, Gate::bad_input);
  const Eigen::Vector3d l_n = x.q_nb * meas.lever_arm_b;
  const Eigen::Vector3d d = x.p_nb_n + l_n - meas.beacon_p_n;
  const double rho = d.norm();
  if (rho < 1e-3) return reject(verdict, Gate::geometry);
  const Eigen::RowVector3d u_t = (d / rho).transpose();
  ins::Update u;
  u.m = 1;
  u.name = "range";
  u.r(0) = meas.range_m - rho;
  u.H.block<1, 3>(0, ins::kPos) = u_t;
  u.H.block<1, 3>(0, ins::kAtt) = -u_t * ins::skew(l_n);
  u.R(0, 0) = meas.sigma_m * meas.sigma_m;
  return gate(x, u, cfg, verdict);
}

double mag_dip(const Eigen::Quaterniond& q_nb, const Eigen::Vector3d& m_b) {
  const Eigen::Vector3d m_n = q_nb * m_b;
  return std::atan2(m_n.z(), std::hypot(m_n.x(), m_n.y()));
}

MagReference capture_mag_reference(const Eigen::Quaterniond& q_nb, const Eigen::Vector3d& m_b) {
  const double norm = m_b.norm();
  if (!std::isfinite(norm) || norm <= 0.0) throw std::invalid_argument("magnetometer reference: zero or non-finite field");
  const Eigen::Vector3d m_n = q_nb * m_b;
  const double h = std::hypot(m_n.x(), m_n.y());
  if (h < kMinFieldHorizontalFraction * norm)
    throw std::invalid_argument("magnetometer reference: field (nearly) vertical, no azimuth");
  return MagReference{norm, std::atan2(m_n.z(), h), std::atan2(m_n.y(), m_n.x())};
}

std::optional<ins::Update> magnetometer_heading_update(const ins::InsState& x, const Eigen::Vector3d& m_b,
                                                       const MagReference& ref, const AidingConfig& cfg,
                                                       Verdict* verdict) {
  if (verdict != nullptr) *verdict = Verdict{};
  const double norm = m_b.norm();
  if (!finite(m_b) || norm <= 0.0 || !(ref.norm_T > 0.0) || !std::isfinite(cfg.mag_sigma_rad) || cfg.mag_sigma_rad <= 0.0)
    return reject(verdict, Gate::bad_input);
  const double ratio = norm / ref.norm_T;
  const double dip = mag_dip(x.q_nb, m_b);
  if (verdict != nullptr) {
    verdict->norm_ratio = ratio;
    verdict->dip_error_rad = dip - ref.dip_rad;
  }
  // Steel and currents change the field's strength and direction; either check catches most of it.
  if (std::abs(ratio - 1.0) > cfg.mag_norm_tolerance) return reject(verdict, Gate::field_norm);
  if (std::abs(dip - ref.dip_rad) > cfg.mag_dip_tolerance_rad) return reject(verdict, Gate::field_dip);
  // Residual: the reference azimuth minus the azimuth in n of the field resolved with the estimated
  // attitude (= psi_mag - psi_est with psi_mag from the tilt-compensated field). With
  // R_est -> (I + [d x]) R_est the resolved field m_n moves by d x m_n, so
  // H = -g [m_n x], g = d atan2(m_y, m_x) / d m_n = [-m_y, m_x, 0] / (m_x^2 + m_y^2): the z column is 1
  // (heading), the x/y columns carry the tilt error through the vertical field (tan(dip) each).
  const Eigen::Vector3d m_n = x.q_nb * m_b;
  const double h2 = m_n.x() * m_n.x() + m_n.y() * m_n.y();
  if (std::sqrt(h2) < kMinFieldHorizontalFraction * norm) return reject(verdict, Gate::geometry);
  const Eigen::RowVector3d g(-m_n.y() / h2, m_n.x() / h2, 0.0);
  ins::Update u;
  u.m = 1;
  u.name = "magnetometer";
  u.r(0) = wrap_angle(ref.azimuth_n_rad - std::atan2(m_n.y(), m_n.x()));
  u.H.block<1, 3>(0, ins::kAtt) = -g * ins::skew(m_n);
  u.R(0, 0) = cfg.mag_sigma_rad * cfg.mag_sigma_rad;
  return gate(x, u, cfg, verdict);
}

std::optional<ins::Update> heading_hold_update(const ins::InsState& x, double psi_hold_rad, const AidingConfig& cfg,
                                               Verdict* verdict) {
  if (verdict != nullptr) *verdict = Verdict{};
  if (!std::isfinite(psi_hold_rad) || !std::isfinite(cfg.heading_hold_sigma_rad) || cfg.heading_hold_sigma_rad <= 0.0)
    return reject(verdict, Gate::bad_input);
  return heading_update(x, psi_hold_rad, cfg.heading_hold_sigma_rad, "heading_hold", cfg, verdict);
}

}  // namespace memsnav::nav::aiding
