# The bearing predicted to the object's centre (the seed's model) or to the centre of the
# box its footprint projects to (filter.semantic.box_centre; docs/results.md, "How far
# from optimal"): classroom and office, 10 seeds.
#   semloc sweep scenarios/sweeps/box_centre.yaml -o out/sweeps/box_centre -j2
name: box_centre
scenarios: [../classroom.yaml, ../office.yaml]
seeds: 10
grid:
  localization.filter.semantic.box_centre: [false, true]
