#include "memsnav/sensor/analog.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::sensor {

Transfer nominal_transfer(const AnalogSensorProfile& p) {
  return Transfer{p.zero_V.nominal(), p.sensitivity_V_per_si.nominal()};
}

Transfer correct_for_supply(const AnalogSensorProfile& p, const Transfer& at_ref, double ref_supply_V, double supply_V) {
  if (!(ref_supply_V > 0.0) || !(supply_V > 0.0) || !std::isfinite(supply_V) || !std::isfinite(ref_supply_V))
    throw std::invalid_argument("correct_for_supply: supply voltages must be finite and > 0");
  if (p.ratiometric) {
    const double k = supply_V / ref_supply_V;
    return Transfer{at_ref.zero_V * k, at_ref.sensitivity_V_per_si * k};
  }
  const double dV = supply_V - ref_supply_V;
  Transfer t = at_ref;
  if (!std::isnan(p.sensitivity_supply_frac_per_V)) t.sensitivity_V_per_si *= 1.0 + p.sensitivity_supply_frac_per_V * dV;
  if (!std::isnan(p.null_supply_si_per_V)) t.zero_V += at_ref.sensitivity_V_per_si * p.null_supply_si_per_V * dV;
  return t;
}

Transfer transfer_at_supply(const AnalogSensorProfile& p, double supply_V) {
  return correct_for_supply(p, nominal_transfer(p), p.supply_nominal_V, supply_V);
}

double volts_to_si(const Transfer& t, double Vo) {
  if (!(std::fabs(t.sensitivity_V_per_si) > 0.0) || !std::isfinite(t.sensitivity_V_per_si))
    throw std::invalid_argument("volts_to_si: sensitivity must be finite and non-zero");
  return (Vo - t.zero_V) / t.sensitivity_V_per_si;
}

double si_to_volts(const Transfer& t, double x) { return t.zero_V + t.sensitivity_V_per_si * x; }

double accel_volts_to_mps2(double Vo_V, double B_V, double SF_V_per_g) {
  if (!(std::fabs(SF_V_per_g) > 0.0)) throw std::invalid_argument("accel_volts_to_mps2: SF must be non-zero");
  return units::g_to_mps2((Vo_V - B_V) / SF_V_per_g);
}

double gyro_volts_to_radps(double Vo_V, double null_V, double S_V_per_dps) {
  if (!(std::fabs(S_V_per_dps) > 0.0)) throw std::invalid_argument("gyro_volts_to_radps: S must be non-zero");
  return units::dps_to_radps((Vo_V - null_V) / S_V_per_dps);
}

double swing_low_V(const AnalogSensorProfile& p, double supply_V) {
  (void)supply_V;  // the low swing is a fixed distance above ground in both data sheets
  return p.swing_low_V;
}

double swing_high_V(const AnalogSensorProfile& p, double supply_V) {
  if (std::isnan(supply_V) || !p.swing_high_tracks_supply) return p.swing_high_V;
  return p.swing_high_V + (supply_V - p.supply_nominal_V);
}

bool beyond_swing(const AnalogSensorProfile& p, double Vo_V, double supply_V) {
  const double lo = swing_low_V(p, supply_V);
  const double hi = swing_high_V(p, supply_V);
  return (!std::isnan(lo) && Vo_V <= lo) || (!std::isnan(hi) && Vo_V >= hi);
}

double temperature_volts_to_K(const TemperatureSensor& ts, double V) {
  if (!(ts.scale_V_per_K > 0.0)) throw std::invalid_argument("temperature sensor scale must be > 0");
  return ts.T_ref_K + (V - ts.V_at_ref) / ts.scale_V_per_K;
}

double temperature_K_to_volts(const TemperatureSensor& ts, double T_K) {
  return ts.V_at_ref + ts.scale_V_per_K * (T_K - ts.T_ref_K);
}

double rc_bandwidth_hz(double R_ohm, double C_F) {
  if (!(R_ohm > 0.0) || !(C_F > 0.0) || !std::isfinite(R_ohm) || !std::isfinite(C_F))
    throw std::invalid_argument("rc_bandwidth_hz: R and C must be finite and > 0");
  return 1.0 / (2.0 * std::numbers::pi * R_ohm * C_F);
}

double rc_capacitor_F(double R_ohm, double f_hz) {
  if (!(R_ohm > 0.0) || !(f_hz > 0.0) || !std::isfinite(R_ohm) || !std::isfinite(f_hz))
    throw std::invalid_argument("rc_capacitor_F: R and f must be finite and > 0");
  return 1.0 / (2.0 * std::numbers::pi * R_ohm * f_hz);
}

double rc_gain(double fc_hz, double f_hz) {
  if (!(fc_hz > 0.0)) throw std::invalid_argument("rc_gain: corner must be > 0");
  const double r = f_hz / fc_hz;
  return 1.0 / std::sqrt(1.0 + r * r);
}

double rc_noise_fraction_above(double fc_hz, double f_hz) {
  if (!(fc_hz > 0.0) || f_hz < 0.0) throw std::invalid_argument("rc_noise_fraction_above: bad frequencies");
  return 1.0 - 2.0 / std::numbers::pi * std::atan(f_hz / fc_hz);
}

}  // namespace memsnav::sensor
