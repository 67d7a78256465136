// Shared by the update benchmarks.
#pragma once

#include "localization/mcl/particle_cloud.h"

namespace semloc {

// What a motion model does to the headings, for an update benchmark that runs no motion
// model: every heading turned by 1e-9 rad, one way on even iterations and back on odd
// ones, so that the update takes each heading's cos and sin as it does after a predict
// (HeadingTrig keeps them while the headings stay put). One pass over the headings.
inline void TurnHeadings(ParticleCloud* cloud, long iteration) {
  const double d = iteration % 2 == 0 ? 1e-9 : -1e-9;
  for (double& t : cloud->theta) t += d;
}

}  // namespace semloc
