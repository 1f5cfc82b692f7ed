#pragma once
// Unit conversions. SI inside memsnav; every other unit appears only at the edges, with a suffix on the
// name (_deg, _dps, _g, _mg, _mV, _counts, ...). Convert here, never with inline literals.
#include <numbers>

namespace memsnav::units {

inline constexpr double kStandardGravity = 9.80665;  ///< m/s^2 per g (CGPM 1901), the report's g
inline constexpr double kPi = std::numbers::pi;

constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }
constexpr double g_to_mps2(double g) { return g * kStandardGravity; }
constexpr double mps2_to_g(double mps2) { return mps2 / kStandardGravity; }
constexpr double mg_to_mps2(double mg) { return mg * 1e-3 * kStandardGravity; }
constexpr double mps2_to_mg(double mps2) { return mps2 / kStandardGravity * 1e3; }
constexpr double ug_to_mps2(double ug) { return ug * 1e-6 * kStandardGravity; }
constexpr double mps2_to_ug(double mps2) { return mps2 / kStandardGravity * 1e6; }
constexpr double mV_to_V(double mV) { return mV * 1e-3; }
constexpr double V_to_mV(double V) { return V * 1e3; }
constexpr double degC_to_K(double degC) { return degC + 273.15; }
constexpr double K_to_degC(double K) { return K - 273.15; }
constexpr double dps_to_radps(double dps) { return deg_to_rad(dps); }
constexpr double radps_to_dps(double radps) { return rad_to_deg(radps); }
/// Angle random walk: deg/sqrt(h) -> rad/sqrt(s) (= rad/s/sqrt(Hz)).
constexpr double deg_per_sqrt_h_to_rad_per_sqrt_s(double v) { return deg_to_rad(v) / 60.0; }
constexpr double rad_per_sqrt_s_to_deg_per_sqrt_h(double v) { return rad_to_deg(v) * 60.0; }
/// Bias: deg/h -> rad/s.
constexpr double deg_per_h_to_radps(double v) { return deg_to_rad(v) / 3600.0; }
constexpr double radps_to_deg_per_h(double v) { return rad_to_deg(v) * 3600.0; }
/// Velocity random walk: m/s/sqrt(h) -> m/s/sqrt(s) (= m/s^2/sqrt(Hz)).
constexpr double mps_per_sqrt_h_to_mps_per_sqrt_s(double v) { return v / 60.0; }
constexpr double mps_per_sqrt_s_to_mps_per_sqrt_h(double v) { return v * 60.0; }

}  // namespace memsnav::units
