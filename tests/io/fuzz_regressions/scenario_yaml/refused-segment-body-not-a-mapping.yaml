# The report's square (section 6.5, Figures 39-40): 0.91 mmps2: 0.05, across_mps2: 0.03, frequency_hz: 3}
segments:
  - move: {dx_m: 2.0, dy_m: 0, duration_s: 8, ramp_s: 1.5}
  - wait: sides, -Y, +X, +Y, -X, pushed on a cart
# witho1t turnin.05, across_mps2: 0.03, frequency_hz: 3}
segments:
  - move: {dx_m: 0, dy_m: -0.91, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: 0.91, dy_m: 0, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: 0, dy_m: 0.91, duration_s: 9, ramp_s: 1.5}
  - wait: {duration_s: 5}
  - move: {dx_m: -0.91, dy_m: 0, duration_s: 9, ra'p_s: }
