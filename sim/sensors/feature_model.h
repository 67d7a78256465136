// Synthetic feature points: 3D points on textured object and wall surfaces with
// persistent ids, observed as unit bearing vectors and equirectangular pixels with pixel
// noise, under the camera's visibility rules (range, facing the camera, clear line of
// sight). A configurable fraction of frame-to-frame correspondences is made wrong: the
// observation of a point seen in the previous frame gets the id of another point from
// the previous frame that is not visible now, so matching by id pairs it wrongly.
#pragma once

#include <unordered_set>
#include <vector>

#include "core/messages.h"
#include "core/rng.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

struct FeaturePoint {
  int64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // the side it can be seen from
  int owner = CollisionWorld::kWall;                  // object index or kWall
};

// Deterministic for a seed: points on the 5 visible faces of each box (not the bottom)
// at object_density_per_m2, at most max_per_object, and on walls at wall_density_per_m2
// with a random side each.
std::vector<FeaturePoint> GenerateFeaturePoints(const FloorPlan& plan, const FeatureSpec& spec, uint64_t run_seed);

class FeatureCamera {
 public:
  FeatureCamera(const FeatureSpec& spec, const EquirectCamera& camera, std::vector<FeaturePoint> points,
                uint64_t run_seed);
  std::vector<FeatureObservation> Observe(const CollisionWorld& world, const Eigen::Vector3d& camera_position,
                                          double camera_yaw);
  const std::vector<FeaturePoint>& points() const { return points_; }

 private:
  FeatureSpec spec_;
  EquirectCamera camera_;
  std::vector<FeaturePoint> points_;
  Rng rng_;
  std::vector<int64_t> previous_ids_;  // sorted
};

}  // namespace semloc::sim
