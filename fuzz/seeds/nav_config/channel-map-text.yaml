noise:
  gyroscope_noise_density: 3e-4
channel_map: "t=c0:ms, acc_x=c1:mg, acc_y=-c2:mg, acc_z=-c3:mg, gyro_z=-c6:dps"
