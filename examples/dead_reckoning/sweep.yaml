# Semantic MCL, laser MCL and the dead-reckoning plugin on the classroom, 3 seeds, every
# method told the start pose (init: prior) and given the robot's wheel odometry. Build the
# plugin first (docs/plugins.md), then from the repository root:
#   semloc sweep examples/dead_reckoning/sweep.yaml -o out/sweeps/dead_reckoning
name: dead_reckoning
scenarios: [../../scenarios/classroom.yaml]
seeds: 3
set: {sensors.odometry: {}, localization.init: prior, localization.prior: [1.2, 1.2, 0]}
configurations:
  - {localization.method: semantic}
  - {localization.method: laser}
  - {localization.method: plugin, localization.plugin.library: out/dead_reckoning/libsemloc_dead_reckoning.so}
