# The fused filter in the office (docs/results.md, "Semantics and laser in one filter"),
# 5 seeds. The office is walked with a hand-held camera and IMU: an odometer is added
# for the laser method, which needs one; the semantic and fused filters keep the IMU
# motion model of the walker (use_odometry: false). Configurations as fused_ablation.yaml.
#   semloc sweep scenarios/sweeps/fused_office.yaml -o out/sweeps/fused_office
name: fused_office
scenarios: [../office.yaml]
seeds: 5
set: {sensors.odometry.rate: 20}
configurations:
  - {localization.method: laser}
  - {localization.method: semantic, localization.filter.semantic.use_odometry: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 1, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.1, localization.filter.semantic.box_centre: false}
