# A real building from a real log: Freiburg building 079, its map built by
# `semloc map build` from the corrected CARMEN log in data/laser/ (data/maps/freiburg_079.*;
# docs/results.md has the commands). Simulated here: a robot with the log's laser (SICK
# LMS-like: 180 deg, 360 beams at 0.5 deg, 80.99 m, 4.5 scans/s) and wheel odometry drives
# the central corridor and turns in place. The real scans replay with
#   semloc import carmen data/laser/freiburg-079-corrected.log.gz -o out/fr079
#   semloc run scenarios/freiburg_079.yaml --dataset out/fr079 -o out/fr079_run
name: freiburg_079
seed: 79
duration: 120
world:
  map: ../data/maps/freiburg_079.yaml
trajectory:
  waypoints: [[-17.0, 0.3], [6.0, 0.3]]
  speed: 0.5
  max_accel: 0.5
  max_yaw_rate: 0.8
  loop: true
  camera_height: 0.4
  rotations: [{at: 0, angle: 6.2832}]
sensors:
  odometry: {rate: 20}
  laser: {rate: 4.5, fov_deg: 179.5, beams: 360, range_max: 80.99, height: 0.3}
localization: {filter: {particles: 10000}}
expect: {frames_over_1m: 0, lost_frames: 0, position_error_mean_m: 0.5, orientation_error_mean_rad: 0.06, convergence_time_s: 80, seeds: 3}
