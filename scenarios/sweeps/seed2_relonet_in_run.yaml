# Seed 2 inside `semloc run`: laser MCL through the kidnap of each seed-2-like scene with
# and without Relo-Net as its relocalizer (at the start, and when the scans stop fitting
# the map), 5 seeds; the fourth row reports the pose with hysteresis between modes
# (localization.filter.mode_switch_ratio), the last two verify the cloud's modes by scan
# matching in a sharp field (localization.filter.laser.verify, LaserMcl's ModeVerifier). Needs the canonical regressor and the 8-mode model of
# docs/results.md, run from the repository root:
#   semloc reloc train scenarios/corridor_symmetric.yaml scenarios/hall_symmetric.yaml \
#       -o out/reloc/relonet6c.pt --epochs 20 --canonical
#   semloc reloc train scenarios/corridor_symmetric.yaml scenarios/hall_symmetric.yaml \
#       -o out/reloc/relonet6cw8.pt --canonical --modes 8
#   semloc sweep scenarios/sweeps/seed2_relonet_in_run.yaml -o out/sweeps/seed2_relonet
name: seed2_relonet_in_run
scenarios: [../corridor_symmetric.yaml, ../hall_symmetric.yaml]
seeds: 5
configurations:
  - {localization.filter.augmented.alpha_fast: 0.1}
  - {localization.reloc.model: out/reloc/relonet6c.pt}
  - {localization.reloc.model: out/reloc/relonet6cw8.pt}
  - {localization.reloc.model: out/reloc/relonet6cw8.pt, localization.filter.mode_switch_ratio: 2}
  - {localization.reloc.model: out/reloc/relonet6cw8.pt, localization.filter.laser.verify.enabled: true}
  - {localization.reloc.model: out/reloc/relonet6cw8.pt, localization.filter.mode_switch_ratio: 2, localization.filter.laser.verify.enabled: true}
