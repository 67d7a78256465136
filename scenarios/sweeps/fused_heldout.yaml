# The fused filter's tempered setting on seeds it was not chosen on (docs/results.md,
# "Semantics and laser in one filter"): fused_ablation.yaml and fused_box_centre.yaml
# measured seeds 1-5, where bearings predicted to box centres and tempered to a geometric
# mean of weight 0.3 were the setting within the better single sensor's spread on every
# scene; here seeds 6-10 of the same scenes, against laser and semantic MCL and the
# fused filter's default (the product).
#   semloc sweep scenarios/sweeps/fused_heldout.yaml -o out/sweeps/fused_heldout -j2
name: fused_heldout
scenarios: [../corridor_symmetric.yaml, ../storeroom.yaml]
seeds: [6, 7, 8, 9, 10]
set: {sensors.camera.rate: 15}
configurations:
  - {localization.method: laser}
  - {localization.method: semantic}
  - {localization.method: fused, localization.filter.semantic.fusion: product, localization.filter.semantic.box_centre: false}
  - {localization.method: fused, localization.filter.semantic.fusion: geometric, localization.filter.semantic.smoothing_lambda: 0.3, localization.filter.semantic.box_centre: true}
