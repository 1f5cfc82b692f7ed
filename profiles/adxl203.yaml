# ADXL203 dual-axis +-1.7 g accelerometer (the report's accelerometer, section 5.1.1.1).
# Every figure is from the ADXL103/ADXL203 data sheet Table 1 as reproduced in the report's Appendix B
# (T_A = -40..+125 degC, Vs = 5 V, Cx = Cy = 0.1 uF). Keys carry their units; see docs/profiles.md.
# "+-" figures are written {typ_abs: a, max_abs: b}: signed limits -b..+b, typical magnitude a.
format_version: 1
type: accelerometer
name: ADXL203
description: Analog Devices ADXL203 dual-axis +-1.7 g iMEMS accelerometer, ratiometric analog outputs
datasheet: "Analog Devices ADXL103/ADXL203 data sheet, Table 1 Specifications (report Appendix B, ref. 35)"
axes: [x, y]

supply_V: {min: 3, typ: 5, max: 6}          # operating voltage range; specified at 5 V
supply_nominal_V: 5
ratiometric: true                           # 0 g = Vs/2 and sensitivity proportional to Vs (report 5.1.1.1)

range_g: 1.7                                # measurement range, +- (guaranteed minimum)
sensitivity_mV_per_g: {min: 960, typ: 1000, max: 1040}
sensitivity_per_supply_mV_per_V_per_g: {min: 186, max: 215}   # footnote 3, Vs = 4.75..5.25 V
sensitivity_tempco_pct: {typ_abs: 0.3}      # ambient -> T_min/T_max
zero_V: {min: 2.4, typ: 2.5, max: 2.6}      # 0 g voltage at Vs = 5 V
zero_deviation_mg: {typ_abs: 25}            # initial 0 g deviation from ideal, 25 degC
zero_tempco_mg_per_degC: {typ_abs: 0.1, max_abs: 0.8}
nonlinearity_pct_fs: {typ: 0.2, max: 1.25}
cross_axis_pct: {typ: 1.5, max: 3}
package_alignment_deg: 1
axis_to_axis_alignment_deg: 0.1

noise_density_ug_per_sqrt_hz: 110
output_noise_mV_rms: {typ: 1, max: 3}
output_noise_bandwidth_hz: 4000             # "< 4 kHz"

filter_R_kohm: {min: 24, typ: 32, max: 40}  # R_int; bandwidth = 1/(2 pi 32 kOhm C)
filter_C_uF: {min: 0.002, max: 10}          # Cx, Cy range
default_C_uF: 0.1                           # evaluation board C2 = C3 (report Table 1): ~50 Hz
bandwidth_hz: {min: 0.5, max: 2500}         # footnote 6
resonant_frequency_khz: 5.5

self_tests:
  - pin: ST
    response_mV: {min: 450, typ: 750, max: 1100}   # output change, ST 0 -> 1 (cubic in Vs)
    logic_high_min_V: 4
    logic_low_max_V: 1

output_swing_low_V: {typ: 0.05, max: 0.2}   # no load
output_swing_high_V: {min: 4.5, typ: 4.8}   # no load, Vs = 5 V
supply_current_mA: {typ: 0.7, max: 1.1}
turn_on_time_ms: 20
temperature_range_degC: {min: -40, max: 125}
