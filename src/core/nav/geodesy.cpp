#include "memsnav/nav/geodesy.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace memsnav::nav {

namespace {
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
}

Eigen::Vector3d geodetic_to_ecef(double lat, double lon, double h) {
  const double s = std::sin(lat), c = std::cos(lat);
  const double N = kWgs84A_m / std::sqrt(1.0 - kE2 * s * s);  // prime vertical radius
  return {(N + h) * c * std::cos(lon), (N + h) * c * std::sin(lon), (N * (1.0 - kE2) + h) * s};
}

Eigen::Vector3d ecef_to_geodetic(const Eigen::Vector3d& r) {
  const double p = std::hypot(r.x(), r.y());
  const double lon = std::atan2(r.y(), r.x());
  double lat = std::atan2(r.z(), p * (1.0 - kE2));
  double h = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double s = std::sin(lat);
    const double N = kWgs84A_m / std::sqrt(1.0 - kE2 * s * s);
    h = p / std::cos(lat) - N;
    lat = std::atan2(r.z(), p * (1.0 - kE2 * N / (N + h)));
  }
  return {lat, lon, h};
}

Eigen::Matrix3d R_ned_from_ecef(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d R;
  R << -sl * co, -sl * so, cl,
       -so, co, 0.0,
       -cl * co, -cl * so, -sl;
  return R;
}

LocalNed::LocalNed(double lat0, double lon0, double h0)
    : lat0_(lat0), lon0_(lon0), h0_(h0), r0_(geodetic_to_ecef(lat0, lon0, h0)), R_ne_(R_ned_from_ecef(lat0, lon0)) {}

Eigen::Vector3d LocalNed::ned(double lat, double lon, double h) const { return ned_of_ecef(geodetic_to_ecef(lat, lon, h)); }

Eigen::Vector3d LocalNed::ned_of_ecef(const Eigen::Vector3d& r) const { return R_ne_ * (r - r0_); }

}  // namespace memsnav::nav
