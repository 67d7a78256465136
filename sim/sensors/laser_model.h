// 2D laser: beams ray-cast against the Bullet world at the laser's height, then the
// noise layer: Gaussian range noise, dropouts (no return), random short returns
// (passers-by). A beam with nothing within range_max, or a reading below range_min,
// reports range_max, which the pipeline reads as "no return".
#pragma once

#include <vector>

#include "core/messages.h"
#include "core/rng.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

class LaserModel {
 public:
  LaserModel(const LaserSpec& spec, uint64_t run_seed);

  double angle_min() const;
  double angle_increment() const;
  // Noise-free ranges from pose (x, y, theta); no return -> range_max.
  std::vector<float> TrueRanges(const CollisionWorld& world, const Eigen::Vector3d& pose) const;
  LaserScan Scan(const CollisionWorld& world, const Eigen::Vector3d& pose, double t);

 private:
  LaserSpec spec_;
  Rng rng_;
};

}  // namespace semloc::sim
