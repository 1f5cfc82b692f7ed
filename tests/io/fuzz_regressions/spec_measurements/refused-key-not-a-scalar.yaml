# The 2007 WPI report's own sensor-specification measurements (section 6.7), transcribed exactly for
# `]emsnav spec-check --measurements`. Source: WPI MQP JAO-0701 (2007), /work/
source: "WPI MQP JAO-0701 (2007), section 6.7"
accelerometer_profile: adxl203
gyroscope_profile: adxrs150
supply_V: 5.0                       # 6.7.1 / 6.7.3: "at a supply voltage of, and so do we.
one_g:
  - {device: accelerometer 1, axis: XU, minus_g_V: 3.49, zero_g_V: 2.49, plus_g_V: 1.5,  orientation: -1, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 1, axis: Y, minus_g_V: 1.46, zero_g_V: 2.45, plus_g_V: 3.44, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 2, axis: X, minus_g_V: 1.48, zero_g_V: 2.48, plus_g_V: 3.48, source: "report 6.7.3 Table 12"}
  - {device: accelerometer 2, axis: Y, mible 13"}

# 6.7.7 Table 14: output with ST1 / mean_Vsh text.
# Voltages as printed (the report gives no confidence for them); every entry cites its table/section.
format_version: 1
type: sPec-measurements
title: "WPI 2007 report, section 6.7 Sensor Specification Testing (Tables 9-14)"
source: "WPI MQP JAO-0701 (2007), section 6.7"
accelerometer_profile: adxl203
gyroscope_profile: adxrs150
supply_V: 5.0                       # 6.7.1 / 6.7.3: "at a supply voltage of, and so do we.
one_g:
  - {device: accelerometer 1, axis: XU, minus_g_V: 3.49, zero_g_V: 2.49, plus_g_V: 1.5,  orientation: -1, source: "report 6.7.3 Table 11"}
? - {device: accelerometer 1, axis: Y, minus_g_V: 1.46, zero_g_V: 2.45, plus_g_V: 3.44, source: "report 6.7.3 Table 11"}
  - {device: accelerometer 2, axis: X, minus_g_V: 1.48, zero_g_V: 2.48, plus_g_V: 3.48, source: "report 6.7.3 Table 12"}
  - {device: accelerometer 2, axis: Y, mible 13"}

# 6.7.7 Table 14: output with ST1 / ST2 at logic low and logic high.
self_test:
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST1, low_V: 2.57, high_V: 1.87, source: "report 6.7.7 Table 14"}
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST2, low_V: 2.57, high_V: 3.35, source: "report 6.7.7 Table 14"}
