# ADXRS300 +-300 deg/s yaw-rate gyroscope. The report (sections 4.5.2 and 5.1.2) names it but does not
# reproduce its data sheet: the figures below are the report's, and the ones the report does not give are
# ADXRS150 family values assumed (same package family: 180 kOhm R_OUT, temperature sensor, 0.2 deg/s/g).
# `provenance` marks every figure that is assumed rather than quoted. Do not treat assumed figures as
# guaranteed limits of the ADXRS300.
format_version: 1
type: gyroscope
name: ADXRS300
description: Analog Devices ADXRS300 +-300 deg/s single-axis yaw-rate gyroscope (figures partly assumed)
datasheet: "WPI MQP JAO-0701 (2007) sections 4.5.2 and 5.1.2; remaining figures assumed from the ADXRS150 data sheet Table 1 (report Appendix A)"
axes: [z]

supply_V: {min: 4.75, typ: 5.00, max: 5.25}  # report 4.5.2 ("minimum of 4.75 V to a maximum of 5.25 V")
supply_nominal_V: 5
ratiometric: false

range_dps: 300                              # report 4.5.2 ("up to +-300 deg/s")
sensitivity_mV_per_dps: {min: 4.6, typ: 5, max: 5.4}   # report 4.5.2: 5 mV/deg/s +-8 %
nonlinearity_pct_fs: {typ: 0.1}
sensitivity_supply_pct_per_V: 0.7
zero_V: {typ: 2.50}
zero_drift_over_temp_mV: {max_abs: 300}
null_supply_dps_per_V: 1
g_sensitivity_dps_per_g: 0.2

rate_noise_density_dps_per_sqrt_hz: 0.1     # report 4.5.2 (upper end of 0.05..0.1 deg/s/sqrt(Hz))

filter_R_kohm: {typ: 180}
default_C_nF: 22

temperature_sensor:
  V_at_ref_V: 2.50
  T_ref_K: 298
  scale_mV_per_K: 8.4

output_swing_low_V: {min: 0.25}
output_swing_high_V: {max: 4.75}
output_swing_high_tracks_supply: true
supply_current_mA: {min: 6.0, max: 8.0}     # report 4.5.2 ("quiescent supply current from 6 to 8 mA")
temperature_range_degC: {min: -40, max: 85} # report 4.5.2

provenance:
  supply_V: "report 4.5.2"
  range_dps: "report 4.5.2"
  sensitivity_mV_per_dps: "report 4.5.2 (5 mV/deg/s +-8 %)"
  rate_noise_density_dps_per_sqrt_hz: "report 4.5.2"
  supply_current_mA: "report 4.5.2"
  temperature_range_degC: "report 4.5.2"
  nonlinearity_pct_fs: "assumed: ADXRS150 family value"
  sensitivity_supply_pct_per_V: "assumed: ADXRS150 family value"
  zero_V: "assumed: ADXRS150 family value (2.50 V null)"
  zero_drift_over_temp_mV: "assumed: ADXRS150 family value"
  null_supply_dps_per_V: "assumed: ADXRS150 family value"
  g_sensitivity_dps_per_g: "assumed: ADXRS150 family value (report brief: 0.2 deg/s/g)"
  filter_R_kohm: "assumed: ADXRS150 family value (R_OUT 180 kOhm)"
  default_C_nF: "assumed: ADXRS150 evaluation board value"
  temperature_sensor: "assumed: ADXRS150 family value (2.50 V at 298 K, 8.4 mV/K)"
  output_swing_low_V: "assumed: ADXRS150 family value"
  output_swing_high_V: "assumed: ADXRS150 family value (Vs - 0.25 V)"
