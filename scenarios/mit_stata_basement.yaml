# A real building: the MIT Stata Center basement as a ROS map_server map (data/maps/, from
# mit-racecar/racecar_simulator): an RGB PNG with a non-zero origin yaw (3.14). The robot
# drives the north corridor east to west, the west corridor south and the south
# corridor back east, with a Hokuyo-like laser and wheel odometry.
name: mit_stata_basement
seed: 32
duration: 180
world:
  map: ../data/maps/stata_basement.yaml
trajectory:
  waypoints: [[5.15, -1.0], [-54.38, -0.9], [-54.32, 34.06], [-22.32, 34.01]]
  speed: 0.8
  max_accel: 0.5
  max_yaw_rate: 0.8
  loop: false
  camera_height: 0.4
sensors:
  odometry: {rate: 20}
  laser: {rate: 10, height: 0.3}
localization: {}
expect: {frames_over_1m: 0, lost_frames: 0, position_error_mean_m: 0.08, orientation_error_mean_rad: 0.015, convergence_time_s: 100, seeds: 3}
