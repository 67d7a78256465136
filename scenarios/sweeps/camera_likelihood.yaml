# The bearing likelihood's walls and misses in semloc run (docs/results.md, "Camera-only
# relocalization"): the office from global initialisation and through the kidnap of
# resection_office.yaml (at 100 s from the corridor into the south-east room), semantic
# MCL with augmented MCL and resection, under the seed's likelihood, with the walls'
# occlusion, and with occlusion and negative information (detection_prob 0.5), 10 seeds.
#   semloc sweep scenarios/sweeps/camera_likelihood.yaml -o out/sweeps/camera_likelihood
name: camera_likelihood
scenarios: [../office.yaml]
seeds: 10
set: {trajectory.kidnaps: [{t: 100.0, to: [20.5, 4.0, 1.5708], resume: 10}]}
configurations:
  - {localization.resection.enabled: true}
  - {localization.resection.enabled: true, localization.filter.semantic.occlusion: true}
  - {localization.resection.enabled: true, localization.filter.semantic.occlusion: true, localization.filter.semantic.detection_prob: 0.5}
