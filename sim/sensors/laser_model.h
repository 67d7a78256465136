// 2D laser: beams cast through the world at the laser's height (horizontal rays: the
// exact 2D caster, sim/world/segment_grid.h), then the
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
  // Noise-free ranges from pose (x, y, theta); no return -> range_max. caster: kBullet
  // for the comparison benchmark (bench/micro/sim_benchmark.cc).
  std::vector<float> TrueRanges(const CollisionWorld& world, const Eigen::Vector3d& pose,
                                CollisionWorld::Caster caster = CollisionWorld::Caster::kAuto) const;
  LaserScan Scan(const CollisionWorld& world, const Eigen::Vector3d& pose, double t);

 private:
  LaserSpec spec_;
  Rng rng_;
};

}  // namespace semloc::sim
