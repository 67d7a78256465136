# Camera-only relocalization in the near-symmetric semantic scene (docs/results.md,
# "Camera-only relocalization"): rooms_semantic and rooms_semantic_marked (the same with
# objects in its corridor) from global initialisation and through their kidnap, semantic
# MCL with augmented MCL alone against augmented MCL plus resection, and resection with
# the bearing likelihood's occlusion and negative information (detection_prob 0.5, the
# site protocol's value); 10 seeds.
#   semloc sweep scenarios/sweeps/resection_rooms.yaml -o out/sweeps/resection_rooms
name: resection_rooms
scenarios: [../rooms_semantic.yaml, ../rooms_semantic_marked.yaml]
seeds: 10
configurations:
  - {localization.resection.enabled: false}
  - {localization.resection.enabled: true}
  - {localization.resection.enabled: true, localization.filter.semantic.occlusion: true, localization.filter.semantic.detection_prob: 0.5}
