# How far from optimal the semantic filter is (docs/metrics.md, "The posterior
# Cramér-Rao bound"), and whether more particles bring it closer: classroom and office,
# with and without feature points, against the particle count, 3 seeds.
#   semloc sweep scenarios/sweeps/pcrlb_particles.yaml -o out/sweeps/pcrlb_particles
name: pcrlb_particles
scenarios: [../classroom.yaml, ../office.yaml]
seeds: 3
grid:
  localization.feature_points: [true, false]
  localization.filter.particles: [500, 2000, 10000, 50000]
plots:
  - {x: localization.filter.particles, metric: efficiency_position, series: localization.feature_points}
  - {x: localization.filter.particles, metric: efficiency_orientation, series: localization.feature_points}
