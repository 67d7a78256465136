# The resection relocalizer's periodic round (localization.resection.check_frames 30:
# docs/results.md, "Seed 2's site protocol in the near-symmetric semantic scene") in
# walking runs, and with it resection.accumulate: the office, rooms_semantic and
# rooms_semantic_marked, 10 seeds, under the seed's bearing likelihood and with
# occlusion and negative information (detection_prob 0.5).
#   semloc sweep scenarios/sweeps/resection_check.yaml -o out/sweeps/resection_check -j2
name: resection_check
scenarios: [../office.yaml, ../rooms_semantic.yaml, ../rooms_semantic_marked.yaml]
seeds: 10
set: {localization.resection.enabled: true}
configurations:
  - {}
  - {localization.resection.check_frames: 30}
  - {localization.filter.semantic.occlusion: true, localization.filter.semantic.detection_prob: 0.5}
  - {localization.filter.semantic.occlusion: true, localization.filter.semantic.detection_prob: 0.5, localization.resection.check_frames: 30}
  - {localization.resection.check_frames: 30, localization.resection.accumulate: true}
  - {localization.filter.semantic.occlusion: true, localization.filter.semantic.detection_prob: 0.5, localization.resection.check_frames: 30, localization.resection.accumulate: true}
