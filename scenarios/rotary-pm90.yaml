# SR50 rotary stage (report 6.3): +90 deg at 2 deg/s, hold, then -90 deg back.
format_version: 1
type: scenario
name: rotary-pm90
preroll_s: 20
postroll_s: 10
segments:
  - turn: {angle_deg: 90, rate_dps: 2, ramp_s: 0.5}
  - wait: {duration_s: 10}
  - turn: {angle_deg: -90, rate_dps: 2, ramp_s: 0.5}
