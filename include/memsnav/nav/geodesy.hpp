#pragma once
// WGS-84 geodesy for position fixes: geodetic (latitude, longitude, ellipsoidal height) -> ECEF -> a
// local north-east-down frame about a chosen origin. Pure functions, SI (radians, metres).
#include <Eigen/Core>

namespace memsnav::nav {

/// WGS-84 semi-major axis, m, and flattening.
inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

/// ECEF position, m, of a geodetic point: latitude and longitude in rad, height above the ellipsoid in m.
Eigen::Vector3d geodetic_to_ecef(double lat_rad, double lon_rad, double height_m);
/// Geodetic (lat rad, lon rad, height m) of an ECEF position, m (Bowring's iteration, < 1 mm near
/// the surface).
Eigen::Vector3d ecef_to_geodetic(const Eigen::Vector3d& r_e_m);
/// Rotation from ECEF to the local NED frame at (lat, lon), rad: v_ned = R_ne(lat, lon) * v_ecef.
Eigen::Matrix3d R_ned_from_ecef(double lat_rad, double lon_rad);

/// A local NED frame about an origin (geodetic, rad and m): positions in m north, east, down of it.
class LocalNed {
 public:
  LocalNed(double lat0_rad, double lon0_rad, double height0_m);
  /// NED position, m, of a geodetic point (rad, rad, m).
  Eigen::Vector3d ned(double lat_rad, double lon_rad, double height_m) const;
  /// NED position, m, of an ECEF position, m.
  Eigen::Vector3d ned_of_ecef(const Eigen::Vector3d& r_e_m) const;
  const Eigen::Vector3d& origin_ecef_m() const { return r0_; }
  double lat0_rad() const { return lat0_; }
  double lon0_rad() const { return lon0_; }
  double height0_m() const { return h0_; }

 private:
  double lat0_, lon0_, h0_;
  Eigen::Vector3d r0_;
  Eigen::Matrix3d R_ne_;
};

}  // namespace memsnav::nav
