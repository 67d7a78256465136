# Semantics and laser in one filter (docs/results.md): laser MCL, semantic MCL and the
# fused filter on the scenes that defeat each sensor alone, 5 seeds. corridor_symmetric
# (ten look-alike rooms: the laser cannot tell them apart, their furniture can) gets a
# camera; storeroom's shelves give the laser plenty and hide most objects from the
# camera. Every method uses the robot's wheel odometry. The fused filter runs with the
# bearings as the semantic method weighs them (a product over a frame's bearings), then
# tempered to a geometric mean of weight 1, 0.3 and 0.1 (localization.filter.semantic.
# fusion, smoothing_lambda): bearings arrive at 15 Hz with errors correlated over about
# a second, while a scan at 10 Hz counts as 10 independent beams (laser.independent_beams).
#   semloc sweep scenarios/sweeps/fused_ablation.yaml -o out/sweeps/fused_ablation
name: fused_ablation
scenarios: [../corridor_symmetric.yaml, ../storeroom.yaml]
seeds: 5
set: {sensors.camera.rate: 15}
configurations:
  - {localization.method: laser}
  - {localization.method: semantic}
  - {localization.method: fused, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 1, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.1, localization.filter.semantic.box_centre: false}
