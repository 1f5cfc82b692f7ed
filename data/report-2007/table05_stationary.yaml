# Report Table 5 "Stationary Data Collection Results" (WPI MQP JAO-0701, 2007, section 6.2).
# 15 stationary runs of 250 points (~0.165 s each, "about one minute"), final configuration (1 Hz
# capacitors) WITH the 0.15 m/s^2 software threshold of section 5.2.4. Numbers exactly as printed.
format_version: 1
type: report-table
name: table05_stationary
table: "Table 5"
section: "6.2"
title: "Stationary Data Collection Results"
conditions: "250 points per run, 1 Hz capacitors fitted, 0.15 m/s^2 threshold on, bias from 50 points"
columns: [test, x_final_m, y_final_m, gyro_final_deg]
rows:
  - [1, 0.000, 0.000, 1.71477]
  - [2, -0.00001, 0.000, 2.32843]
  - [3, -0.21626, 2.16446, 7.51689]
  - [4, 0.21407, 1.89577, -9.39405]
  - [5, -0.02879, 0.97474, 2.53040]
  - [6, 0.822340, 2.415108, 1.743650]
  - [7, -0.000008, 0.000, -2.582086]
  - [8, -0.000027, -0.000001, 1.669407]
  - [9, 2.577790, 0.157705, 7.488987]
  - [10, -0.000004, 0.000, -2.797097]
  - [11, 1.197604, 0.007033, -5.818635]
  - [12, -0.028986, 4.461288, 1.629695]
  - [13, 4.024572, 1.347391, -9.156627]
  - [14, 1.153845, 1.583025, -6.019371]
  - [15, -0.000003, 0.000, 3.997300]
# Figures quoted in the text of section 6.2 (the means of |value| over the 15 runs). The report quotes
# 4.4278 deg for the gyro; the rows above give 4.4258 deg (a transcription difference in the report).
quoted:
  mean_abs_x_m: 0.684
  mean_abs_y_m: 1.0004
  mean_abs_heading_deg: 4.4278
  x_drift_mps: 0.0114
  y_drift_mps: 0.01667
  heading_drift_dps: 0.0738
  initial_test_x_m: 13.11262       # Figure 26, initial test (no 1 Hz capacitors, no threshold)
  initial_test_y_m: -38.8474
  threshold_example_x_m: 1.09986   # Figure 27, first test with the threshold
  threshold_example_y_m: 1.64457
  initial_range_min_m: 1           # "as low as 1 meter ... and other times 60 meters of movement"
  initial_range_max_m: 60
  threshold_mps2: 0.15             # section 5.2.4
  noise_max_mps2: 0.2              # section 5.2.4: "random noise up to .2 m/s^2"
  points: 250
