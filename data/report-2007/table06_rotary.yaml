# Report Table 6 "Rate Table Output Summary" (WPI MQP JAO-0701, 2007, section 6.3). SR50 rotary stage,
# +-90 deg at 2 deg/s, 300 points per run, gyro with 1 Hz capacitor; software sensitivity 12.5 mV/(deg/s).
format_version: 1
type: report-table
name: table06_rotary
table: "Table 6"
section: "6.3"
title: "Rate Table Output Summary"
conditions: "+-90 deg at 2 deg/s on the SR50 stage, 300 points per run"
columns: [test, expected_deg, actual_deg]
rows:
  - [1, -90, -88.72871]
  - [2, 90, 100.7575180]
  - [3, -90, -80.44445]
  - [4, 90, 96.1966220]
  - [5, -90, -75.95476]
  - [6, 90, 88.7434840]
  - [7, -90, -93.73247]
  - [8, 90, 84.2346730]
  - [9, -90, -85.71607]
  - [10, 90, 92.9918280]
quoted:
  max_pct_error: 15.6                # test 5 (section 6.3)
  test5_at_stop_deg: -81.18071       # rotation seen when the stage stopped, test 5
  test8_after_drift_deg: 88.7        # "drift back down to 88.7 degrees" (test 8)
  other_tests_within_pct: 14
  rate_dps: 2
  points: 300
