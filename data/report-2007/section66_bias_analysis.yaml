# Report section 6.6 "Error Analysis" (WPI MQP JAO-0701, 2007): threshold removed; software bias from 50
# points vs bias from the whole stationary record; recalibration every 50 points; timing jitter.
format_version: 1
type: report-table
name: section66_bias_analysis
table: "Section 6.6 (Figures 42-47)"
section: "6.6"
title: "Error Analysis: bias estimation and timing"
conditions: "stationary records, no threshold"
columns: []
rows: []
quoted:
  bias_difference_mV: 2.93             # Figure 42: 50-point vs whole-record bias
  final_software_bias_m: -53.197       # Figure 43
  final_whole_bias_m: 1.407            # Figure 44
  block_bias_deviation_mV: 3           # "the bias can deviate from the actual by approximately 3mV"
  recal_test1_before_m: 2.31           # recalibrating every 50 points
  recal_test1_after_m: -0.136
  recal_test2_before_m: -5.809
  recal_test2_after_m: 0.358
  mean_interval_s: 0.165
  interval_jitter_s: 0.001             # "off by at most 1 ms"
  worst_interval_s: 0.26               # "occasionally ... .26 seconds"
  recal_points: 50
