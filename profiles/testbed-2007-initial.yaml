# The report's initial test bed (section 6.2, "initial test"): evaluation-board capacitors, 0.1 uF on the
# ADXL203 (about 50 Hz) and 22 nF on the ADXRS150 (about 40 Hz), sampled at about 6 Hz: the sensor
# bandwidth is far above fs/2 and noise aliases (the report's finding).
format_version: 1
type: testbed
name: testbed-2007-initial
description: WPI 2007 test bed, initial configuration (evaluation-board capacitors, aliasing)
source: "WPI MQP JAO-0701 (2007) sections 5.1.1 Tables 1 and 3, 6.2"
accelerometer: adxl203
gyroscope: adxrs150
accel_C_uF: 0.1
gyro_C_nF: 22
supply_V: 5.0
adc: {bits: 10, vref_V: 5.0}
sample_interval_s: 0.165
sample_interval_max_s: 0.26
calibration_points: 50
channels: [acc_x_counts, acc_y_counts, gyro_z_counts]
