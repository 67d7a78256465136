# The fused filter with the bearings predicted to the objects' box centres
# (filter.semantic.box_centre) and with the detector's drift as a state as well
# (drift_sigma; bearing_model.yaml says where its parameters come from) on
# fused_ablation.yaml's scenes: laser MCL, and the fused filter with the seed's bearing
# model and with box centres, as a product over a frame's bearings and tempered to a
# geometric mean of weight 0.3 (docs/results.md, "Semantics and laser in one filter"),
# 5 seeds.
#   semloc sweep scenarios/sweeps/fused_box_centre.yaml -o out/sweeps/fused_box_centre -j2
name: fused_box_centre
scenarios: [../corridor_symmetric.yaml, ../storeroom.yaml]
seeds: 5
set: {sensors.camera.rate: 15}
configurations:
  - {localization.method: laser}
  - {localization.method: fused, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: true}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: true}
  - {localization.method: fused, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: true, localization.filter.semantic.drift_sigma: 0.0491, localization.filter.semantic.bearing_sigma: 0.0196}
