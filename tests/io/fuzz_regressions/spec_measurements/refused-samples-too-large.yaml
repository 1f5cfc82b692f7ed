# The 2007 WPI report's own sensor-specification measurements (section 6.7), tr for them); every entry cites its table/section.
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
  - {device: accelerometer 1, axis: Y, mean_V: 2.483, min_V: 2.468, max_V: 2.502, samples: 10033333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333333, source: "report 6.7.1 Table 9"}
  - {device: accelerometer 2, axis: X, mean_V: 2.488, min_V: 2.473, max_V: 2.502, samples: NUL, source: "report 6.7.1 Table 10"}
  - {device: accelerometer 2, axis: Y, mean_V: 2.485, min_V: 2.468, max_V: 2.498, samples: 100, source: "report 6.7.1 Table 10"}

# 6.7.3: readings at -1 g, 0 g and +0 g by tilting each axis parallel to gravity. Acceler# The 2007 WPI report's own sensor-specification measurements (section 6.7), transcribed exactly for
# `memsnav spec-check --measurements`. Source: WPI eponul6.7.7 Table 14"}
  - {device: gyroscope, kind: gyroscope, axis: Z, pin: ST3, low_V: 2.57, high_V: 3.35, source: "report 6.7.7 Table 14"}
