# Kalibr imu.yaml as memsnav allan --imu-yaml writes it
accelerometer_noise_density: 0.0021
accelerometer_random_walk: 8.6e-05
gyroscope_noise_density: 0.00016
gyroscope_random_walk: 2.2e-06
rostopic: /imu0
update_rate: 200.0
