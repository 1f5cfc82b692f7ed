# Report section 6.7 "Sensor Specification Testing", Tables 9-14 (WPI MQP JAO-0701, 2007). Breadboard and
# test-bed measurements with a supply, multimeter and oscilloscope. Volts unless the key says otherwise.
format_version: 1
type: report-table
name: tables09_14_spec_tests
table: "Tables 9-14"
section: "6.7"
title: "Sensor Specification Testing"
conditions: "100 samples per zero-g test; +-1 g by tilting; gyro on the SR50 stage at 2 deg/s"
columns: []
rows: []
quoted:
  # Table 9: Accelerometer 1 Zero G Bias Level (6.7.1), 100 samples
  t9_acc1_x_max_V: 2.527
  t9_acc1_x_min_V: 2.497
  t9_acc1_x_ave_V: 2.512
  t9_acc1_y_max_V: 2.502
  t9_acc1_y_min_V: 2.468
  t9_acc1_y_ave_V: 2.483
  # Table 10: Accelerometer 2 Zero G Bias Level
  t10_acc2_x_max_V: 2.502
  t10_acc2_x_min_V: 2.473
  t10_acc2_x_ave_V: 2.488
  t10_acc2_y_max_V: 2.498
  t10_acc2_y_min_V: 2.468
  t10_acc2_y_ave_V: 2.485
  # Table 11: Accelerometer 1 Sensitivity Test (6.7.3); X axis mounted so -1 g reads high
  t11_acc1_x_minus1g_V: 3.49
  t11_acc1_x_0g_V: 2.49
  t11_acc1_x_plus1g_V: 1.5
  t11_acc1_y_minus1g_V: 1.46
  t11_acc1_y_0g_V: 2.45
  t11_acc1_y_plus1g_V: 3.44
  # Table 12: Accelerometer 2 Sensitivity Test
  t12_acc2_x_minus1g_V: 1.48
  t12_acc2_x_0g_V: 2.48
  t12_acc2_x_plus1g_V: 3.48
  t12_acc2_y_minus1g_V: 1.47
  t12_acc2_y_0g_V: 2.51
  t12_acc2_y_plus1g_V: 3.45
  # 6.7.4 Gyroscope zero rotation null
  gyro_null_V: 2.57
  gyro_null_target_V: 2.5
  gyro_rnull_Mohm: 6.1
  # Table 13: Gyroscope Sensitivity Testing (6.7.5)
  t13_zero_rotation_bias_V: 2.603519
  t13_minus2dps_output_V: 2.580146
  t13_difference_V: 0.023374
  t13_sensitivity_mV_per_dps: 11.687
  # Table 14: Gyroscope Self Test (6.7.7)
  t14_st1_low_V: 2.57
  t14_st1_high_V: 1.87
  t14_st1_difference_V: -0.7
  t14_st2_low_V: 2.57
  t14_st2_high_V: 3.35
  t14_st2_difference_V: 0.78
