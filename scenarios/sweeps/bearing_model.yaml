# The bearing model against the bound (docs/results.md, "How far from optimal"):
# classroom and office, 10 seeds, with the seed's model (each bearing to the object's
# centre, its errors independent from frame to frame); with each bearing predicted to the
# centre of the box the object's footprint projects to (filter.semantic.box_centre); and
# with that and the detector's drift as each particle's state (filter.semantic.drift_sigma,
# with the white rest as bearing_sigma). The drift's parameters are the simulator's
# detector's (docs/scenario-format.md, sensors.camera): center_gm_px 15 and
# center_white_px 6 of a 1920 px wide image (0.0491 and 0.0196 rad), gm_tau 1 s.
#   semloc sweep scenarios/sweeps/bearing_model.yaml -o out/sweeps/bearing_model -j2
name: bearing_model
scenarios: [../classroom.yaml, ../office.yaml]
seeds: 10
configurations:
  - {}
  - {localization.filter.semantic.box_centre: true}
  - {localization.filter.semantic.box_centre: true, localization.filter.semantic.drift_sigma: 0.0491, localization.filter.semantic.bearing_sigma: 0.0196}
