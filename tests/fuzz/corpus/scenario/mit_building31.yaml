# A real building: MIT Building 31 as a ROS map_server map (data/maps/, from
# mit-racecar/racecar_simulator). The map's occupied cells are the walls (their cell
# edges, 2.5 m tall); a wheeled robot with a Hokuyo-like laser and wheel odometry drives
# up the west corridor and back down the middle one and turns in place once.
name: mit_building31
seed: 31
duration: 120
world:
  map: ../data/maps/building_31.yaml
trajectory:
  waypoints: [[-17.25, -4.3], [-17.25, 17.9], [-11.25, 17.9], [-11.25, -4.3]]
  speed: 0.6
  max_accel: 0.5
  max_yaw_rate: 0.8
  loop: false
  camera_height: 0.4
  rotations: [{at: 1, angle: 6.2832}]
sensors:
  odometry: {rate: 20}
  laser: {rate: 10, height: 0.3}
# Tracking from a prior, without random particles: from global initialisation this map
# (whose outside is free space too) converged in 2 of 3 seeds with 30 000 particles, and
# augmented MCL's injected particles made one seed jump to a look-alike room
# (docs/results.md).
localization:
  init: prior
  prior: [-17.25, -4.3, 1.5708]
  prior_sigma_xy: 0.5
  prior_sigma_theta: 0.2
  filter: {particles: 5000, augmented: {alpha_slow: 0, alpha_fast: 0}}
expect: {frames_over_1m: 0, lost_frames: 0, position_error_mean_m: 0.08, orientation_error_mean_rad: 0.03, convergence_time_s: 5, seeds: 3}
