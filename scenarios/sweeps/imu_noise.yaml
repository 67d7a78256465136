# The IMU motion model's noise against the bound (docs/results.md, "How far from
# optimal"): the classroom with box-centre bearings, 10 seeds, the default preintegration
# noise (velocity 0.25 m/s/sqrt(s), gyro 0.02 rad/sqrt(s)) and noise nearer the
# simulated IMU's own (its accelerometer's velocity random walk is 0.003 m/s/sqrt(s), its
# gyro's angle random walk 0.000175 rad/sqrt(s); docs/scenario-format.md, sensors.imu),
# with 2 000 and 10 000 particles. The gyro noise is lowered only with the bias as a
# state (filter.semantic.imu.gyro_bias_sigma), which then absorbs a bias.
#   semloc sweep scenarios/sweeps/imu_noise.yaml -o out/sweeps/imu_noise -j2
name: imu_noise
scenarios: [../classroom.yaml]
seeds: 10
set: {localization.filter.semantic.box_centre: true}
configurations:
  - {}
  - {localization.filter.semantic.imu.velocity_noise: 0.01}
  - {localization.filter.particles: 10000}
  - {localization.filter.particles: 10000, localization.filter.semantic.imu.velocity_noise: 0.01}
  - {localization.filter.particles: 10000, localization.filter.semantic.imu.velocity_noise: 0.003}
  - {localization.filter.particles: 10000, localization.filter.semantic.imu.velocity_noise: 0.01, localization.filter.semantic.imu.gyro_noise: 0.005, localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
