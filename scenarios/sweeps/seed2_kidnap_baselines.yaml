# Seed 2, Tables II/III baselines inside `semloc run`: laser MCL through the kidnap of
# each seed-2-like scene, plain MCL (no random particles) against augmented MCL
# (AMCL's alpha_slow / alpha_fast), 5 seeds. The Relo-Net rows of those tables need the
# trained CNN: `semloc reloc eval` (docs/results.md).
#   semloc sweep scenarios/sweeps/seed2_kidnap_baselines.yaml -o out/sweeps/seed2
name: seed2_kidnap_baselines
scenarios: [../corridor_symmetric.yaml, ../hall_symmetric.yaml]
seeds: 5
configurations:
  - {localization.filter.augmented.alpha_slow: 0, localization.filter.augmented.alpha_fast: 0}
  - {localization.filter.augmented.alpha_slow: 0.001, localization.filter.augmented.alpha_fast: 0.1}
