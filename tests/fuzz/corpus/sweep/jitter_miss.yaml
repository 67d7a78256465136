# Accuracy against detection jitter and miss rate (seed 1's pipeline, beyond its tables):
# the classroom walk with the box centre's white jitter and the base miss probability
# swept; 3 seeds per cell. 37 s on 2 cores:
#   semloc sweep scenarios/sweeps/jitter_miss.yaml -o out/sweeps/jitter_miss
name: jitter_miss
scenarios: [../classroom.yaml]
seeds: 3
set: {duration: 90}
grid:
  sensors.camera.center_white_px: [0, 6, 15, 30]
  sensors.camera.miss_base: [0.1, 0.3, 0.6]
plots:
  - {x: sensors.camera.center_white_px, metric: position_error_mean_m, series: sensors.camera.miss_base}
  - {x: sensors.camera.center_white_px, metric: convergence_time_s, series: sensors.camera.miss_base}
