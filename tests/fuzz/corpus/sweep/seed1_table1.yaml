# Seed 1, Table I: localization error with and without feature points, the classroom
# walk over 5 seeds (the same cells as `semloc ablate feature-points scenarios/classroom.yaml`).
#   semloc sweep scenarios/sweeps/seed1_table1.yaml -o out/sweeps/seed1_table1
name: seed1_table1
scenarios: [../classroom.yaml]
seeds: 5
grid:
  localization.feature_points: [true, false]
