# A gyro z bias step at 30 s (docs/results.md, "Faults"), 0.05 and 0.2 rad/s, with the
# seed's IMU motion model (gyro_noise alone absorbs the bias) and with the bias as each
# particle's state (filter.semantic.imu.gyro_bias_sigma 0.02 rad/s, gyro_bias_walk
# 0.01 rad/s/sqrt(s)); and each with the velocity noise at 0.01 m/s/sqrt(s) instead of
# 0.25, the IMU's own velocity random walk being 0.003 (its accelerometer's 300 ug/sqrt(Hz)).
# Every cell predicts bearings to box centres (filter.semantic.box_centre); the last two
# have 10 000 particles.
#   semloc sweep scenarios/sweeps/gyro_bias.yaml -o out/sweeps/gyro_bias -j2
name: gyro_bias
scenarios: [../classroom.yaml]
seeds: 10
configurations:
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}]}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}], localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.2}]}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.2}], localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}], localization.filter.semantic.imu.velocity_noise: 0.01}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}], localization.filter.semantic.imu.velocity_noise: 0.01, localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.2}], localization.filter.semantic.imu.velocity_noise: 0.01, localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
  # 10 000 particles, which the lower velocity noise needs (scenarios/sweeps/imu_noise.yaml)
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}], localization.filter.particles: 10000, localization.filter.semantic.imu.velocity_noise: 0.01}
  - {localization.filter.semantic.box_centre: true, faults: [{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}], localization.filter.particles: 10000, localization.filter.semantic.imu.velocity_noise: 0.01, localization.filter.semantic.imu.gyro_bias_sigma: 0.02, localization.filter.semantic.imu.gyro_bias_walk: 0.01}
