# ADXRS150 +-150 deg/s yaw-rate gyroscope (the report's gyroscope, section 5.1.1.2).
# Every figure is from the ADXRS150 data sheet Table 1 as reproduced in the report's Appendix A
# (T_A = 25 degC, Vs = 5 V, bandwidth 80 Hz (C_OUT = 0.01 uF), 0 deg/s, +-1 g). Clockwise rotation is
# positive output. Keys carry their units; see docs/profiles.md.
format_version: 1
type: gyroscope
name: ADXRS150
description: Analog Devices ADXRS150 +-150 deg/s single-axis yaw-rate gyroscope, non-ratiometric output
datasheet: "Analog Devices ADXRS150 data sheet, Table 1 Specifications (report Appendix A, ref. 29/38)"
axes: [z]

supply_V: {min: 4.75, typ: 5.00, max: 5.25}
supply_nominal_V: 5
ratiometric: false                          # null is referenced to the internal 2.5 V (report 5.1.1.2)

range_dps: 150                              # dynamic range, +-
sensitivity_mV_per_dps: {min: 11.25, typ: 12.5, max: 13.75}          # initial, 25 degC
sensitivity_over_temp_mV_per_dps: {min: 11.25, max: 13.75}           # Vcc = 4.75..5.25 V
nonlinearity_pct_fs: {typ: 0.1}             # best fit straight line
sensitivity_supply_pct_per_V: 0.7           # voltage sensitivity of the sensitivity
zero_V: {typ: 2.50}                         # initial null
zero_drift_over_temp_mV: {max_abs: 300}     # delta from 25 degC at T_min/T_max
null_supply_dps_per_V: 1                    # voltage sensitivity of the null
g_sensitivity_dps_per_g: 0.2                # linear acceleration effect, any axis

rate_noise_density_dps_per_sqrt_hz: 0.05

filter_R_kohm: {typ: 180}                   # R_OUT, internal pole-forming resistor (footnote 4)
default_C_nF: 22                            # evaluation board C3: 40 Hz (report Table 3)
resonant_frequency_khz: 14

self_tests:
  - pin: ST1
    response_mV: {min: -1000, typ: -660, max: -400}   # RATEOUT change, ST1 logic 0 -> 1
    logic_high_min_V: 3.3
    logic_low_max_V: 1.7
  - pin: ST2
    response_mV: {min: 400, typ: 660, max: 1000}
    logic_high_min_V: 3.3
    logic_low_max_V: 1.7

temperature_sensor:
  V_at_ref_V: 2.50                          # V_OUT at 298 K
  T_ref_K: 298
  scale_mV_per_K: 8.4                       # proportional to absolute temperature

output_swing_low_V: {min: 0.25}             # I_OUT = +-100 uA
output_swing_high_V: {max: 4.75}            # Vs - 0.25 V
output_swing_high_tracks_supply: true
reference_V: {min: 2.45, typ: 2.5, max: 2.55}
supply_current_mA: {typ: 6.0, max: 8.0}
turn_on_time_ms: 35                         # power on to +-1/2 deg/s of final
temperature_range_degC: {min: -40, max: 85} # grade A
