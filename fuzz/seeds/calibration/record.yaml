format_version: 1
sensor_serial: demo-01
profile: testbed-2007
created_utc: 2026-12-13T12:50:02Z
method: multi-position
sources:
  - path: /tmp/demo/still.csv
    size_bytes: 1907
    mtime_utc: 2026-12-13T12:50:02Z
    role: still
parameters:
  gyro_z_bias_V: 2.6056695992179861
  gyro_z_bias_std_V: 0.0035106284289838129
  gyro_z_window_first: 0
  gyro_z_window_count: 50
  acc_x_bias_V: 2.5019550342130987
matrices:
  misalignment: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
  scale: {rows: 1, cols: 3, data: [1.01, 0.99, 1]}
notes:
  - 50 samples per channel, gyro first then accelerometers
