# The 2007 WPI report's own sensor-specification measurements (section 6.7), transcribed exactly for
# `memsnav spec-check --measurements`. Source: WPI MQP JAO-0701 (2007), /work/shared/seed report text.
# Voltages as printed (the report gives no confidence for them); every entry cites its table/section.
format_version: 1
type: spec-measurements
title: "WPI 2007 report, section 6.7 Sensor Specification Testing (Tables 9-14)"
source: "WPI MQP JAO-0701 (2007), section 6.7"
accelerometer_profile: adxl203
gyroscope_profile: adxrs150
supply_V: 5.0                       # 6.7.1 / 6.7.3: "at a supply voltage of 5 V"

# 6.7.1: 100 samples per sensor; min, max and average of each axis.
zero_g:
  - {device: accelerometer 1, axis: X, mean_V: 2.512, min_V: 2.497, max_V: 2.527, samples: 100, source: "report 6.7.1 Table 9"}
  - {device: accelerometer 1, axis: Y, mean_V: 2.483, min_V: 2.468, max_V: 2.502, samples: 100, source: "report 6.7.1 Table 9"}
  - {device: accelerometer 2, axis: X, mean_V: 2.488, min_V: 2.473, max_V: 2.502, samples: 100, source: "report 6.7.1 Table 10"}
  - {device: accelerometer 2, axis: Y, mean_V: 2.485, min_V: 2.468, max_V: 2.498, samples: 100, source: "report 6.7.1 Table 10"}

# 6.7.3: readings at -1 g, 0 g and +1 g by tilting each axis parallel to gravity. Accelerometer 1's
# X axis reads 3.49 V at "-1 g" and 1.5 V at "+1 g": its +1 g direction was the other way round
# (orientation -1), which the report treats as a pass, and so do we.
one_g:
  - {device: accelerometer 1, axis: X, minus_g_V: 3.49, zero_g_V: 2.49, plus_g_V: 1.5,  orientation: -1, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 1, axis: Y, minus_g_V: 1.46, zero_g_V: 2.45, plus_g_V: 3.44, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 2, axis: X, minus_g_V: 1.48, zero_g_V: 2.48, plus_g_V: 3.48, source: "report 6.7.3 Table 12"}
  - {device: accelerometer 2, axis: Y, minus_g_V: 1.47, zero_g_V: 2.51, plus_g_V: 3.45, source: "report 6.7.3 Table 12"}

# 6.7.4: "The sensor that was used for this system had a null voltage of 2.57 V" (before the null
# adjustment). Table 13's "Zero Rotation Bias: 2.603519 V" is the null during the rate-table test.
gyro_null:
  - {device: gyroscope, null_V: 2.57, source: "report 6.7.4"}
  - {device: gyroscope, null_V: 2.603519, source: "report 6.7.5 Table 13 (zero rotation bias)"}

# 6.7.5 Table 13: rotary stage at a constant 2 deg/s, output "-2 deg/s" below the null (counter-
# clockwise, hence negative with the ADXRS150's clockwise-positive sign).
gyro_rate:
  - {device: gyroscope, null_V: 2.603519, rate_V: 2.580146, rate_dps: -2, source: "report 6.7.5 Table 13"}

# 6.7.7 Table 14: output with ST1 / ST2 at logic low and logic high.
self_test:
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST1, low_V: 2.57, high_V: 1.87, source: "report 6.7.7 Table 14"}
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST2, low_V: 2.57, high_V: 3.35, source: "report 6.7.7 Table 14"}
