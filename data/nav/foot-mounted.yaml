# memsnav navigation configuration: the default for a foot-mounted IMU (memsnav navigate --config foot-mounted).
# These are the built-in defaults of nav::NavConfig written out (a test keeps the two equal), so running
# without --config gives the same result. One configuration for every foot-mounted dataset: only the
# sensor's noise figures change between sensors, and `memsnav allan --imu-yaml imu.yaml` measures them
# from a still recording; pass both files, later ones override earlier ones:
#   memsnav navigate walk.csv --method zupt-ins --config foot-mounted --config imu.yaml
# Every key carries its unit in its name (or is dimensionless); an unknown key, a wrong unit or a value
# out of range is an error naming this file, the line and the key. Reference: docs/navigation.md.
description: default foot-mounted configuration

gravity_mps2: 9.80665  # local gravity magnitude, m/s^2 (a dataset that states its own: use that)
rate_hz: 0             # nominal sample rate, Hz; 0 = from the timestamps (a given rate is checked against them)
align_s: 0.5           # still time at the start for roll/pitch and bias alignment, s
align_gyro_bias: auto  # initial gyro bias: auto (ins: window, zupt-ins: zero) | window (the alignment mean rate) | zero
gyro_bias_sigma_radps: 0 # 1-sigma of that initial gyro bias, rad/s; 0 = the method's default (ins 1e-3, zupt-ins 1e-4)
smoother: none         # none | rts: a recorded file smoothed backward after the forward pass (ins, zupt-ins; offline)
threshold_mps2: 0      # legacy method only: |a| below this is zeroed, m/s^2; 0 = off

# Sensor noise, Kalibr imu.yaml names and units (continuous-time densities: a filter at f Hz uses
# density * sqrt(f) per sample). These are generic MEMS figures; measure yours with memsnav allan --imu-yaml.
noise:
  accelerometer_noise_density: 0.001  # m/s^2/sqrt(Hz), velocity random walk
  accelerometer_random_walk: 0.0001   # m/s^3/sqrt(Hz), accelerometer bias random walk
  gyroscope_noise_density: 0.0001     # rad/s/sqrt(Hz), angle random walk
  gyroscope_random_walk: 1e-06        # rad/s^2/sqrt(Hz), gyro bias random walk

# Least process noise of the 3-D filters (each entry: max(noise, process_floor)): a foot's unmodelled
# dynamics (heel strike, vibration, linearisation over a fast swing) dwarf a MEMS part's own figures.
# 0.035 = 0.5 m/s^2 per sample at 200 Hz, 6.2e-4 = 0.5 deg/s per sample at 200 Hz (docs/nav_ins.md).
process_floor:
  accelerometer_noise_density: 0.035  # m/s^2/sqrt(Hz)
  accelerometer_random_walk: 0        # m/s^3/sqrt(Hz)
  gyroscope_noise_density: 0.00062    # rad/s/sqrt(Hz)
  gyroscope_random_walk: 0            # rad/s^2/sqrt(Hz)

# Zero-velocity (stance) detection: docs/nav_ins.md.
detector:
  kind: adaptive        # shoe | ared | amv | mag | adaptive; auto = chosen from a recorded file (foot-mounted-auto)
  window_samples: 5     # samples in the test window
  threshold: 0          # dimensionless (the statistic's own units); 0 = the kind's documented default
  sigma_a_mps2: 0       # accelerometer noise per sample for the statistic, m/s^2; 0 = from noise (ins, zupt-ins: 0.01)
  sigma_w_radps: 0      # gyro noise per sample for the statistic, rad/s; 0 = from noise (ins, zupt-ins: 0.1 deg/s)
  min_still_s: 0        # a stance shorter than this is ignored, s
  hysteresis: 1         # leave a stance only when the statistic exceeds threshold * hysteresis (>= 1)
  adaptive_horizon_s: 1.2 # adaptive: span of the running min/max of log10 of the statistic, s
  threshold_floor: 0    # adaptive: lowest threshold (statistic units); 0 = documented default
  threshold_ceiling: 0  # adaptive: highest threshold (statistic units); 0 = documented default

# Measurement noise of the still-period and aiding updates: docs/nav_aiding.md.
aiding:
  zupt_sigma_mps: 0.01          # zero-velocity update, m/s per axis
  zaru_sigma_radps: 0.001       # zero-angular-rate update, rad/s per axis (planar-ekf)
  foot_zaru_sigma_radps: 0.1    # the same for a foot-mounted unit (ins, zupt-ins): a foot rolls in stance
  heading_hold_sigma_rad: 0.001 # heading hold while still, rad
  mag_sigma_rad: 0.05           # magnetometer heading, rad
  mag_norm_tolerance: 0.15      # field-norm gate: |m| within this fraction of the reference
  mag_dip_tolerance_rad: 0.1    # dip-angle gate, rad
  gate_chi2: 0                  # innovation gate (chi-square per update); 0 = off
  fix_heading_sigma_rad: 1      # heading opened at the first position fix without a magnetometer, rad

# Clipped samples (heel strikes reach 5-10 g): what a clipped axis may hide, and when a record is refused.
saturation:
  acc_excess_sigma_mps2: 30     # 1-sigma of what a clipped accelerometer axis may hide, m/s^2 (about 3 g)
  gyro_excess_sigma_radps: 5    # the same for a clipped gyro axis, rad/s (about 290 deg/s)
  hold_off_s: 0.05              # no zero-velocity update within this time after a clipped sample, s
  max_clipped_fraction: 0.5     # a record with more clipped samples than this fraction is refused

# Step-and-heading (--method pdr): docs/nav_planar.md.
pdr:
  weinberg_k: 0.48   # step length = k * (a_max - a_min)^(1/4), m/(m/s^2)^(1/4)
  min_step_s: 0.25   # shortest step interval, s
  peak_mps2: 1       # minimum peak of |f| - g that counts as a step, m/s^2
