# Seed 2 beyond its tables: laser MCL in the real maps against the particle count
# (global initialisation), 3 seeds.
#   semloc sweep scenarios/sweeps/seed2_particles.yaml -o out/sweeps/seed2_particles
name: seed2_particles
scenarios: [../mit_stata_basement.yaml, ../freiburg_079.yaml]
seeds: 3
set: {localization.init: global}
grid:
  localization.filter.particles: [1000, 3000, 10000]
plots:
  - {x: localization.filter.particles, metric: convergence_time_s}
  - {x: localization.filter.particles, metric: position_error_mean_m}
