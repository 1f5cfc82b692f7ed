#include "memsnav/legacy/params.hpp"

#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::legacy {

Params params_from_testbed(const sensor::TestBedConfig& tb) {
  Params p;
  p.adc_bits = tb.adc.bits;
  p.vref_V = tb.adc.vref_V;
  // Profiles are SI: V per (m/s^2) and V per (rad/s); the report works in V/g and V/(deg/s).
  const double acc_V_per_si = tb.accelerometer.sensitivity_V_per_si.nominal();
  const double gyro_V_per_si = tb.gyroscope.sensitivity_V_per_si.nominal();
  if (!std::isfinite(acc_V_per_si) || acc_V_per_si == 0.0)
    throw std::invalid_argument("test bed '" + tb.name + "': accelerometer sensitivity missing");
  if (!std::isfinite(gyro_V_per_si) || gyro_V_per_si == 0.0)
    throw std::invalid_argument("test bed '" + tb.name + "': gyroscope sensitivity missing");
  p.acc_x_sf_V_per_g = acc_V_per_si * units::kStandardGravity;
  p.acc_y_sf_V_per_g = p.acc_x_sf_V_per_g;
  p.gyro_sf_V_per_dps = gyro_V_per_si * units::deg_to_rad(1.0);
  p.validate();
  return p;
}

}  // namespace memsnav::legacy
