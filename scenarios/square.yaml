# The report's square (section 6.5, Figures 39-40): 0.91 m sides, -Y, +X, +Y, -X, pushed on a cart
# without turning, stopping at each corner. Same path as the built-in scenario "square".
format_version: 1
type: scenario
name: square
preroll_s: 20
postroll_s: 10
initial_heading_deg: 0
vibration: {along_mps2: 0.05, across_mps2: 0.03, frequency_hz: 3}
segments:
  - move: {dx_m: 0, dy_m: -0.91, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: 0.91, dy_m: 0, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: 0, dy_m: 0.91, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: -0.91, dy_m: 0, duration_s: 9, ramp_s: 1.5}
