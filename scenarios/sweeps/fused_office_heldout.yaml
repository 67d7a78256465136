# fused_heldout.yaml's comparison in the office (fused_office.yaml's setting: an odometer
# for the laser method; the semantic and fused filters keep the walker's IMU), seeds 6-10.
#   semloc sweep scenarios/sweeps/fused_office_heldout.yaml -o out/sweeps/fused_office_heldout -j2
name: fused_office_heldout
scenarios: [../office.yaml]
seeds: [6, 7, 8, 9, 10]
set: {sensors.odometry.rate: 20}
configurations:
  - {localization.method: laser}
  - {localization.method: semantic, localization.filter.semantic.use_odometry: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.use_odometry: false, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: true}
