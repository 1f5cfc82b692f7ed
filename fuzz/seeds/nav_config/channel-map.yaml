# a user's logger described once: its columns and the navigation settings
gravity_mps2: 9.81
align_s: 1.5
detector:
  kind: shoe
  window_samples: 7
channel_map:
  channels:
    t: "Time (s)"
    acc_x: "Accelerometer X (g)"
    acc_y: {column: "Accelerometer Y (g)", unit: g, sign: -1}
    acc_z: "-Accelerometer Z (g)"
    gyro_x: "Gyroscope X (deg/s)"
    gyro_y: "-Gyroscope Y (deg/s):dps"
    gyro_z: "-Gyroscope Z (deg/s):dps"
