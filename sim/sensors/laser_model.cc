#include "sim/sensors/laser_model.h"

#include <cmath>

#include "core/angles.h"

namespace semloc::sim {

LaserModel::LaserModel(const LaserSpec& spec, uint64_t run_seed) : spec_(spec), rng_(run_seed, "laser") {}

double LaserModel::angle_min() const { return -spec_.fov_deg / 2 * kPi / 180; }

double LaserModel::angle_increment() const { return spec_.fov_deg * kPi / 180 / (spec_.beams - 1); }

std::vector<float> LaserModel::TrueRanges(const CollisionWorld& world, const Eigen::Vector3d& pose,
                                          CollisionWorld::Caster caster) const {
  std::vector<float> ranges(spec_.beams);
  const Eigen::Vector3d from(pose.x(), pose.y(), spec_.height_m);
  for (int i = 0; i < spec_.beams; ++i) {
    const double a = pose.z() + angle_min() + i * angle_increment();
    const Eigen::Vector3d to = from + spec_.range_max_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    const CollisionWorld::Hit hit = world.CastRay(from, to, CollisionWorld::kIgnoreNone, caster);
    ranges[i] = static_cast<float>(hit.hit ? hit.distance : spec_.range_max_m);
  }
  return ranges;
}

LaserScan LaserModel::Scan(const CollisionWorld& world, const Eigen::Vector3d& pose, double t) {
  LaserScan scan;
  scan.t = t;
  scan.angle_min = angle_min();
  scan.angle_increment = angle_increment();
  scan.range_min = spec_.range_min_m;
  scan.range_max = spec_.range_max_m;
  scan.ranges = TrueRanges(world, pose);
  for (float& r : scan.ranges) {
    const double noise = rng_.Normal(spec_.sigma_m);
    const double u = rng_.Uniform();
    const double short_u = rng_.Uniform();
    if (r >= spec_.range_max_m) continue;
    double m = r + noise;
    if (u < spec_.dropout_prob) {
      m = spec_.range_max_m;
    } else if (u < spec_.dropout_prob + spec_.short_return_prob) {
      m = spec_.range_min_m + short_u * (r - spec_.range_min_m);
    }
    if (m < spec_.range_min_m || m > spec_.range_max_m) m = spec_.range_max_m;
    r = static_cast<float>(m);
  }
  return scan;
}

}  // namespace semloc::sim
