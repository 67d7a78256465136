# Camera-only relocalization by bearing resection (docs/results.md, "Camera-only
# relocalization"): the office from global initialisation and through a kidnap from the
# corridor into the south-east room, semantic MCL with augmented MCL alone against
# augmented MCL plus resection (localization.resection), with its default confirm_nats
# (a localized filter is re-seeded only when a hypothesis explains the frame's bearings
# 13.8 nats better) and with 0 (whenever one explains them better at all), 10 seeds.
#   semloc sweep scenarios/sweeps/resection_office.yaml -o out/sweeps/resection_office
name: resection_office
scenarios: [../office.yaml]
seeds: 10
set: {trajectory.kidnaps: [{t: 100.0, to: [20.5, 4.0, 1.5708], resume: 10}]}
configurations:
  - {localization.resection.enabled: false}
  - {localization.resection.enabled: true}
  - {localization.resection.enabled: true, localization.resection.confirm_nats: 0}
