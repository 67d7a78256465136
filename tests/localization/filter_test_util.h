// Fixtures of the filter tests.
#pragma once

#include "localization/mcl/particle_cloud.h"

namespace semloc::testing {

// The filter of the laser tests: plain MCL (no random particles), as LaserMcl's callers
// that want augmented MCL ask for it.
inline FilterOptions PlainFilter(int particles) {
  FilterOptions f;
  f.particles = particles;
  f.alpha_slow = f.alpha_fast = 0;
  return f;
}

}  // namespace semloc::testing
