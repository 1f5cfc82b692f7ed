# Report Table 8 "2-Dimensional Testing Results" (WPI MQP JAO-0701, 2007, section 6.5). Cart with
# wheels; tests 1-10 simultaneous X/Y moves, tests 11-14 the 0.91 m square (expected 0 displacement).
# Test 4's expected Y is printed "-91" (read as -0.91 m; kept as printed here, see `typo`).
format_version: 1
type: report-table
name: table08_planar_2d
table: "Table 8"
section: "6.5"
title: "2-Dimensional Testing Results"
conditions: "simultaneous X/Y moves (tests 1-10) and 0.91 m squares (tests 11-14), threshold on"
columns: [test, expected_x_m, actual_x_m, expected_y_m, actual_y_m]
rows:
  - [1, 0.91, -2.72564, -0.91, -2.601]
  - [2, -0.91, 0.967676, 0.91, 1.56474]
  - [3, 0.91, -4.14731, -0.91, -0.7138]
  - [4, -0.91, 0.110045, -91, 1.00805]
  - [5, 0.91, -0.49959, -0.91, -1.0026]
  - [6, -0.91, -0.89406, 0.91, 0.30127]
  - [7, 1.82, -3.09254, -0.91, 0.92499]
  - [8, -1.82, -0.34287, 0.91, 4.97325]
  - [9, -0.91, -3.86579, -0.91, 0.84072]
  - [10, -0.91, 2.581777, 0.91, -0.5911]
  - [11, 0, -10.9875, 0, 1.52258]
  - [12, 0, -5.89317, 0, 9.13806]
  - [13, 0, -17.814, 0, 1.58804]
  - [14, 0, -9.19892, 0, 5.86668]
typo:
  test4_expected_y_m: -0.91
quoted:
  simultaneous_x_m: -4.15       # text: first test, final X
  simultaneous_y_m: -0.714
  square_side_m: 0.91
  square_final_x_m: -9.2        # Figure 40 (test 14)
  square_final_y_m: 5.9
  max_pct_error_x: 356          # test 3
  max_pct_error_y: 446          # test 8
  simultaneous_points: 50
