# Report Table 7 "1-Dimensional Testing Results" (WPI MQP JAO-0701, 2007, section 6.4). Vernier cart on a
# 227 cm Pasco track, ~10 s moves of ~1 m along +-X and +-Y, 50 points per run, threshold on.
# Test 7 is printed with expected -1.145071 and actual +1.26142: a sign slip, since the text's largest X
# error is 44 % (with +1.26142 it would be 210 %); `typo` gives the reading used for statistics.
# Test 11 likewise prints actual Y -1.00174 for expected +0.958753 (204 %), but the text's largest Y error
# is 141 % (test 13), so it is read as +1.00174. The text's "44 % during test 3" matches test 2 (44.6 %);
# test 3 is 46.4 % as printed.
format_version: 1
type: report-table
name: table07_track_1d
table: "Table 7"
section: "6.4"
title: "1-Dimensional Testing Results"
conditions: "cart on the 227 cm track, ~10 s moves, 50 points per run"
columns: [test, expected_x_m, actual_x_m, expected_y_m, actual_y_m]
rows:
  - [1, 1.05918, 1.16038, 0, -0.31213]
  - [2, 1.061928, 0.58839, 0, 1.11700]
  - [3, 0.965888, 0.51752, 0, 0.25410]
  - [4, 1.056715, 1.15592, 0, 0.36282]
  - [5, -1.171139, -1.16119, 0, -0.13594]
  - [6, -1.114339, -1.14245, 0, -0.39100]
  - [7, -1.145071, 1.26142, 0, 0.68877]
  - [8, -1.041348, -1.18705, 0, -0.02730]
  - [9, 0, -0.68119, 0.95793, 1.02471]
  - [10, 0, 0.24124, 0.941036, 0.22436]
  - [11, 0, 2.23994, 0.958753, -1.00174]
  - [12, 0, 0.60942, -1.170828, -1.16827]
  - [13, 0, -0.11610, -1.280076, -3.08291]
  - [14, 0, 1.46459, -1.206811, -2.17393]
typo:
  test7_actual_x_m: -1.26142
  test11_actual_y_m: 1.00174
quoted:
  max_pct_error_x: 44      # test 3
  max_pct_error_y: 141     # test 13
  min_pct_error: 0.8
  track_length_m: 2.27
  points: 50
  duration_s: 10
