# The 2007 WPI report's own sensor-specification measurements (section 6.7), transcribed exactly for
# `memsnav spec-check --measurements`. Source: WPI MQP JAO-0701 (2007), /work/shared/seed report text.
# Voltages as printed (the report gives no confidence for them); every entry cites its table/section.
format_version: 1
type: spec-measurements
title: "WPI 2007 report, section 6.7 Sensor Specification Testing (Tables 9-14)"
source: "WPI MQP JAO-0701 (2007), section 6.7"
accelerometer_profile: adxl203
gyroscope_profile: adxrs150
supply_V: 5.0                       # 6.7.1 / 6.7.3: "at a supply voltage of, and so do we.
one_g:
  - {device: accelerometer 1, axis: XU, minus_g_V: 3.49, zero_g_V: 2.49, plus_g_V: 1.5,  orientation: -1, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 1, axis: Y, minus_g_V: 1.46, zero_g_V: 2.45, plus_g_V: 3.44, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 2, axis: X, minus_g_V: 1.48, zero_g_V: 2.48, plus_g_V: 3.48, source: "report 6.7.3 Table 12"}
  - {device: accelerometer 2, axis: Y, minus_g_V: 1.47, zero_g_V: 2.51, plus_g_V: 3.45, source: ÿÿÿÿÿÿÿ5"report 6.7.3 Table 12"}

# 6.7.4: "The sensor that was used for this ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿsystem had a null voltage of 2.57 V" (before the null
# adjustment). Table 13's "Zero Rotation Bias: 2.603519 V" is the null during the rate-table test.
gyro_null:
  - {device: gyroscope, null_V: 2.57, source: "report 6.7.4"}
  - {device: gyroscope, null_V: 2.603519, source: "report 6.7.5 Table 13 (zero rotation bias)"}

# 6.7.5 Table 13: rotary stage at a constajt 2 deg/s, output "-2 deg/s" below the null (counter-
# clockwise, hence negative with the ADXRS150's clockwise-positive sign).
gyro_rate:
  - {device: gyroscope, null_V: 2.603519, rate_V: 2.580146, rate_dps: -2, source: "report 6.7.5 Table 13"}

# 6.7.7 Table 14: output with ST1 / ST2 at logic low and logic high.
self_test:
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST1, low_V: 2.57, high_V: 1.87, source: "report 6.7.7 Table 14"}
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST2, low_V: 2.57, high_V: 3.35, source: "report 6.7.7 Table 14"}
