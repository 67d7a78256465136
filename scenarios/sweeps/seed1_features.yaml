# Seed 1 with real image features: AKAZE vs ORB vs synthetic feature points on rendered
# images (the cells of `semloc ablate features scenarios/classroom_images.yaml`).
#   semloc sweep scenarios/sweeps/seed1_features.yaml -o out/sweeps/seed1_features
name: seed1_features
scenarios: [../classroom_images.yaml]
seeds: 5
grid:
  localization.features: [akaze, orb]
