# The seed-1 setting (Pathak et al., semantic localization from bounding boxes and
# feature points): a classroom of about 10 x 8 m, a person carrying a 360-degree
# camera and an IMU at about 1.2 m, walking for about 3 minutes. The laser stands for
# the seed's ground-truth rig.
name: classroom
seed: 1
duration: 180
world:
  walls:
    - {points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], height: 3.0}
  objects:
    - {class: door,   x: 0.0,  y: 1.5,  z: 0.0, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: door,   x: 8.6,  y: 8.0,  z: 0.0, yaw: 0.0,    size: [0.9, 0.05, 2.1]}
    - {class: window, x: 2.5,  y: 0.0,  z: 0.9, yaw: 0.0,    size: [1.4, 0.05, 1.3]}
    - {class: window, x: 5.0,  y: 0.0,  z: 0.9, yaw: 0.0,    size: [1.4, 0.05, 1.3]}
    - {class: window, x: 7.5,  y: 0.0,  z: 0.9, yaw: 0.0,    size: [1.4, 0.05, 1.3]}
    - {class: board,  x: 10.0, y: 4.0,  z: 0.9, yaw: 1.5708, size: [3.0, 0.05, 1.2]}
    - {class: board,  x: 3.0,  y: 8.0,  z: 1.0, yaw: 0.0,    size: [1.5, 0.05, 1.0]}
    - {class: table,  x: 2.5,  y: 3.0,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: table,  x: 5.0,  y: 3.0,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: table,  x: 7.5,  y: 3.0,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: table,  x: 2.5,  y: 5.2,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: table,  x: 5.0,  y: 5.2,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: table,  x: 7.5,  y: 5.2,  yaw: 0.0, size: [1.4, 0.7, 0.75]}
    - {class: chair,  x: 2.15, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 2.85, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 4.65, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 5.35, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 7.15, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 7.85, y: 2.4,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 2.15, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 2.85, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 4.65, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 5.35, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 7.15, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
    - {class: chair,  x: 7.85, y: 4.6,  yaw: 0.0, size: [0.45, 0.45, 0.9]}
trajectory:
  # around the room, down the aisle between the table rows, back along the front
  waypoints: [[1.2, 1.2], [8.8, 1.2], [8.8, 6.8], [1.2, 6.8], [1.2, 3.9], [8.8, 3.9], [8.8, 1.2]]
  speed: 0.7
  max_accel: 0.6
  max_yaw_rate: 1.2
  loop: true
  camera_height: 1.2
  pauses: [{at: 3, duration: 2.0}]
  gait: {bob_amplitude: 0.02, step_frequency: 1.8, sway_amplitude: 0.03}
sensors:
  camera: {rate: 15, width: 1920, height: 960}
  features: {}
  imu: {rate: 200}
  laser: {rate: 10, height: 1.0}
localization: {}
expect: {position_error_mean_m: 0.25, orientation_error_mean_rad: 0.08, convergence_time_s: 20, seeds: 3}
