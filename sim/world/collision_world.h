// The Bullet collision world of a floor plan, for line of sight and laser ray casting.
// All static geometry (every wall as a vertical quad from the floor to its height, every
// object as its 12-triangle box) is one btBvhTriangleMeshShape in a btCollisionWorld
// with a btDbvtBroadphase: measured here, a ray costs ~0.9 us against such a mesh and
// ~1.9 us against btBoxShape objects (docs/performance.md). A triangle -> owner table
// lets a ray ignore the object it is aimed at. A horizontal ray (the 2D laser's: from and
// to at one height) goes instead to the world's SegmentGrid, the exact 2D caster
// (sim/world/segment_grid.h), 4-24x faster than Bullet's and without its float error;
// a line of sight asks that grid first too, and Bullet only what a lid could change.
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

  // Which caster a ray takes: kAuto gives horizontal rays to the 2D caster and all others
  // to Bullet; the other two force one (the tests and benchmarks compare them).
  enum class Caster { kAuto, kBullet, kPlanar };

  explicit CollisionWorld(const FloorPlan& plan);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // First surface along from -> to, skipping triangles of ignore_owner. kPlanar takes a
  // horizontal ray only (from.z() == to.z(); std::invalid_argument otherwise).
  Hit CastRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner = kIgnoreNone,
              Caster caster = Caster::kAuto) const;
  // True when nothing (except ignore_owner) lies strictly between from and to. kAuto asks
  // the SegmentGrid first, which decides from the vertical surfaces what no lid can
  // change (SegmentGrid::LineOfSight), and Bullet the rest; kBullet asks only Bullet.
  bool LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner = kIgnoreNone,
                   Caster caster = Caster::kAuto) const;

  // The 8 corners of an object's box in the map frame (bit 0: +x, 1: +y, 2: top).
  static std::array<Eigen::Vector3d, 8> Corners(const MapObject& object);


 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semloc::sim
