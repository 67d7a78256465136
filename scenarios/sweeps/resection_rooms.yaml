# Camera-only relocalization in the near-symmetric semantic scene (docs/results.md,
# "Camera-only relocalization"): rooms_semantic from global initialisation and through
# its kidnap, semantic MCL with augmented MCL alone against augmented MCL plus resection,
# 10 seeds.
#   semloc sweep scenarios/sweeps/resection_rooms.yaml -o out/sweeps/resection_rooms
name: resection_rooms
scenarios: [../rooms_semantic.yaml]
seeds: 10
configurations:
  - {localization.resection.enabled: false}
  - {localization.resection.enabled: true}
