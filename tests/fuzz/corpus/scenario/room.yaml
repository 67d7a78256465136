name: room
seed: 7
duration: 6
world:
  walls:
    - {points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], height: 3.0}
  objects:
    - {class: door,   x: 0.0, y: 2.0, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: window, x: 5.0, y: 8.0, z: 0.9, yaw: 0.0, size: [1.5, 0.05, 1.2]}
    - {class: board,  x: 10.0, y: 4.0, z: 0.9, yaw: 1.5708, size: [2.0, 0.05, 1.2]}
    - {class: table,  x: 3.0, y: 4.0, yaw: 0.0, size: [1.2, 0.6, 0.75]}
    - {class: chair,  x: 7.0, y: 3.0, yaw: 0.0, size: [0.45, 0.45, 0.9]}
trajectory:
  waypoints: [[1, 1], [9, 1], [9, 7], [1, 7]]
  speed: 0.8
  loop: true
  camera_height: 1.2
sensors:
  camera: {rate: 15, width: 960, height: 480}
  features: {}
  imu: {rate: 200}
  odometry: {rate: 20}
  laser: {rate: 10, beams: 181}
localization: {}
expect: {}
