// The Bullet collision world of a floor plan, for line of sight and laser ray casting.
// All static geometry (every wall as a vertical quad from the floor to its height, every
// object as its 12-triangle box) is one btBvhTriangleMeshShape in a btCollisionWorld
// with a btDbvtBroadphase: measured here, a ray costs ~0.9 us against such a mesh and
// ~1.9 us against btBoxShape objects (docs/performance.md). A triangle -> owner table
// lets a ray ignore the object it is aimed at.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>

#include "core/floor_plan.h"

namespace semloc::sim {

class CollisionWorld {
 public:
  static constexpr int kWall = -1;       // owner of wall triangles
  static constexpr int kIgnoreNone = -2;

  struct Hit {
    bool hit = false;
    double distance = 0;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    int owner = kIgnoreNone;  // object index, or kWall
  };

  explicit CollisionWorld(const FloorPlan& plan);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // First surface along from -> to, skipping triangles of ignore_owner.
  Hit CastRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner = kIgnoreNone) const;
  // True when nothing (except ignore_owner) lies strictly between from and to.
  bool LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner = kIgnoreNone) const;

  // The 8 corners of an object's box in the map frame (bit 0: +x, 1: +y, 2: top).
  static std::array<Eigen::Vector3d, 8> Corners(const MapObject& object);


 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semloc::sim
