# The report's final test bed (sections 5.1, 6.2, 6.6): ADXL203 + ADXRS150 read by the Robostix 10-bit
# ADC (5 V reference, counts x 5/1023), about 6 samples/s, with the 1 Hz anti-aliasing capacitors fitted
# after the aliasing finding of section 6.2 (4.7 uF on X and Y, 0.88 uF on the gyro output).
format_version: 1
type: testbed
name: testbed-2007
description: WPI 2007 test bed, final configuration (1 Hz bandwidth capacitors)
source: "WPI MQP JAO-0701 (2007) sections 5.1.2, 5.2.1-5.2.3, 6.2, 6.6"
accelerometer: adxl203
gyroscope: adxrs150
accel_C_uF: 4.7
gyro_C_uF: 0.88
supply_V: 5.0
adc: {bits: 10, vref_V: 5.0}
sample_interval_s: 0.165                    # average interval (6.6)
sample_interval_max_s: 0.26                 # occasional worst case (6.6)
calibration_points: 50                      # step 1 (5.2.1)
channels: [acc_x_counts, acc_y_counts, gyro_z_counts]
