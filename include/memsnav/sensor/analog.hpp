#pragma once
// Analog sensor transfer functions driven by datasheet profiles: Vo = zero + S * input (report 5.2.1:
// A = (Vo - B)/SF; gyro rate = (Vo - null)/S), supply-voltage correction, output swing, the ADXRS150
// temperature sensor, and the RC output filter. SI everywhere: V, m/s^2, rad/s, K, ohm, F, Hz.
#include "memsnav/sensor/profile.hpp"

namespace memsnav::sensor {

/// Zero level and sensitivity of one channel at one supply voltage.
struct Transfer {
  double zero_V = kNaN;               ///< output at zero input, V (0 g bias B / gyro null)
  double sensitivity_V_per_si = kNaN; ///< V per (m/s^2) or V per (rad/s)
};

/// The datasheet's typical transfer function at supply_nominal_V.
Transfer nominal_transfer(const AnalogSensorProfile& p);

/// Move a transfer function known at ref_supply_V to supply_V.
///  * ratiometric (ADXL203): zero and sensitivity scale with supply_V / ref_supply_V (0 g = Vs/2);
///  * non-ratiometric (ADXRS150): the null is referenced to the internal 2.5 V and only moves by the
///    datasheet's voltage sensitivities: S *= 1 + sensitivity_supply_frac_per_V * dVs and
///    zero += S_ref * null_supply_si_per_V * dVs (each term skipped when the profile leaves it NaN;
///    the datasheet gives magnitudes, the sign is taken as positive).
/// Throws std::invalid_argument for non-positive supplies.
Transfer correct_for_supply(const AnalogSensorProfile& p, const Transfer& at_ref, double ref_supply_V,
                            double supply_V);
/// nominal_transfer moved to a measured supply.
Transfer transfer_at_supply(const AnalogSensorProfile& p, double supply_V);

/// Output volts -> measurand (m/s^2 or rad/s): (Vo - zero) / S. Throws if S is 0 or NaN.
double volts_to_si(const Transfer& t, double Vo);
/// Measurand -> output volts: zero + S * x.
double si_to_volts(const Transfer& t, double x);
/// Report form for the accelerometer: A = (Vo - B)/SF with SF in V/g, result in m/s^2.
double accel_volts_to_mps2(double Vo_V, double B_V, double SF_V_per_g);
/// Report form for the gyro: rate = (Vo - null)/S with S in V/(deg/s), result in rad/s.
double gyro_volts_to_radps(double Vo_V, double null_V, double S_V_per_dps);

/// Lowest / highest output the sensor can reach at supply_V (NaN = nominal), V. NaN when not given.
double swing_low_V(const AnalogSensorProfile& p, double supply_V = kNaN);
double swing_high_V(const AnalogSensorProfile& p, double supply_V = kNaN);
/// True when Vo is at or beyond the output swing (the reading may be clipped).
bool beyond_swing(const AnalogSensorProfile& p, double Vo_V, double supply_V = kNaN);

/// ADXRS150 TEMP pin: volts -> kelvin and back (V = V_ref + scale * (T - T_ref)).
double temperature_volts_to_K(const TemperatureSensor& ts, double V);
double temperature_K_to_volts(const TemperatureSensor& ts, double T_K);

/// One-pole RC filter: f = 1/(2 pi R C), Hz; C = 1/(2 pi R f), F (report 6.2). Throws for R, C, f <= 0.
double rc_bandwidth_hz(double R_ohm, double C_F);
double rc_capacitor_F(double R_ohm, double f_hz);
/// |H(f)| of the one-pole filter with corner fc.
double rc_gain(double fc_hz, double f_hz);
/// Fraction of white-noise power passed by the one-pole filter that lies above f (Hz):
/// 1 - (2/pi) atan(f / fc). It folds back below f when f is the Nyquist frequency.
double rc_noise_fraction_above(double fc_hz, double f_hz);

}  // namespace memsnav::sensor
