# A scripted L-shaped path: 2 m forward, turn right 90 deg, 1.5 m forward (n-frame displacements).
format_version: 1
type: scenario
name: corridor-l
preroll_s: 20
postroll_s: 10
vibration: {along_mps2: 0.05, across_mps2: 0.03, frequency_hz: 3}
segments:
  - move: {dx_m: 2.0, dy_m: 0, duration_s: 8, ramp_s: 1.5}
  - wait: {duration_s: 2}
  - turn: {angle_deg: 90, rate_dps: 30, ramp_s: 0.5}
  - wait: {duration_s: 2}
  - move: {dx_m: 0, dy_m: 1.5, duration_s: 6, ramp_s: 1.5}
