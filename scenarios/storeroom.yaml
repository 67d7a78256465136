# A storeroom for the fused method's ablation (docs/results.md, "Semantics and laser in
# one filter"): 16 x 10 m with four rows of 2.2 m shelving, uneven in length, one of
# them broken by a gap. The shelves give the laser (at 0.3 m) plenty to fit and hide
# most of the room's few objects from the camera (at 1.0 m): from an aisle it sees that
# aisle's objects and the walls' doors and board at its ends. A wheeled robot with
# odometry drives every aisle and is kidnapped once, from the third aisle to the fourth.
name: storeroom
seed: 1
duration: 150
world:
  walls:
    - {points: [[0, 0], [16, 0], [16, 10], [0, 10], [0, 0]], height: 3.0}
    - {points: [[3, 2.5], [13, 2.5]], height: 2.2}
    - {points: [[2, 5], [10, 5]], height: 2.2}
    - {points: [[11.5, 5], [14, 5]], height: 2.2}
    - {points: [[4, 7.5], [15, 7.5]], height: 2.2}
    - {points: [[14.5, 0], [14.5, 0.6]], height: 2.2}
  objects:
    - {class: door, x: 0.0, y: 1.2, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: door, x: 16.0, y: 8.8, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: board, x: 8.0, y: 10.0, z: 1.0, yaw: 0.0, size: [1.6, 0.05, 1.1]}
    - {class: chair, x: 6.0, y: 0.5, yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: table, x: 12.0, y: 5.8, yaw: 0.0, size: [1.2, 0.6, 0.75]}
    - {class: chair, x: 5.0, y: 9.5, yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: plant, x: 0.5, y: 6.2, yaw: 0.0, size: [0.4, 0.4, 1.1]}
trajectory:
  waypoints: [[1.0, 1.25], [13.8, 1.25], [13.8, 3.75], [1.0, 3.75], [1.0, 6.25], [15.5, 6.25], [15.5, 8.75], [1.0, 8.75]]
  speed: 0.5
  max_accel: 0.5
  max_yaw_rate: 0.8
  loop: true
  camera_height: 1.0
  kidnaps: [{t: 80.0, to: [8.0, 8.75, 3.1416], resume: 7}]
sensors:
  camera: {rate: 15, width: 1920, height: 960}
  features: {}
  odometry: {rate: 20}
  laser: {rate: 10, height: 0.3}
# The fused filter as it comes (its defaults: bearings to box centres as a geometric mean
# of weight 0.3). The bounds: the means over seeds 1-10 of that setting
# (scenarios/sweeps/fused_box_centre.yaml's config 4, fused_heldout.yaml's config 3:
# 0.053 m and 0.0108 rad) plus about four seed-to-seed standard deviations (0.012 m,
# 0.0012 rad); convergence and kidnap recovery above the worst 3-seed means (26 s, 2.7 s).
localization: {method: fused}
expect: {position_error_mean_m: 0.10, orientation_error_mean_rad: 0.016, convergence_time_s: 30, kidnap_recovery_s: 5, seeds: 3}
