#include <numbers>
#include <stdexcept>

#include "memsnav/sensor/profile.hpp"

namespace memsnav::sensor {

double AnalogSensorProfile::bandwidth_hz(double C_F) const {
  const double R = filter_R_ohm.nominal();
  if (!(R > 0.0) || !(C_F > 0.0)) throw std::invalid_argument("bandwidth_hz: R and C must be > 0");
  return 1.0 / (2.0 * std::numbers::pi * R * C_F);
}

double AnalogSensorProfile::capacitor_for_bandwidth_F(double f_hz) const {
  const double R = filter_R_ohm.nominal();
  if (!(R > 0.0) || !(f_hz > 0.0)) throw std::invalid_argument("capacitor_for_bandwidth_F: R and f must be > 0");
  return 1.0 / (2.0 * std::numbers::pi * R * f_hz);
}

}  // namespace memsnav::sensor
