// Horizontal rays through a 2.5D world, exactly and fast. Every surface semloc's worlds
// hold is vertical -- a wall is its polyline extruded from the floor to its height, an
// object's sides its footprint's four edges extruded over [z, z + height] -- so a ray in a
// horizontal plane (the 2D laser's) meets exactly the segments whose height interval
// holds the plane's height, and the first of them is a 2D ray--segment intersection.
// The segments are binned in a uniform grid over the world's bounding box (about one cell
// per segment) and a ray walks the cells it crosses (Amanatides & Woo's traversal),
// stopping at the first cell whose exit lies beyond the nearest hit so far. Doubles
// throughout: exact to rounding, where Bullet's single-precision triangle test is off by up
// to ~1e-4 m at 10 m (tests/sim/segment_grid_test.cc).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/floor_plan.h"

namespace semloc::sim {

class SegmentGrid {
 public:
  struct Hit {
    bool hit = false;
    double distance = 0;  // along the ray, from its origin
    int owner = 0;        // object index, or the owner given for walls
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // of the segment hit, unit, facing the ray
    double from_end_m = 0;  // from the hit point to the segment's nearer end
  };

  // wall_owner: the owner walls' segments report (CollisionWorld::kWall).
  SegmentGrid(const FloorPlan& plan, int wall_owner);

  // The first segment the ray from `from` along the unit vector `dir` meets in the plane
  // at `height`, before `length`, skipping those of ignore_owner.
  Hit Cast(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double height, double length,
           int ignore_owner) const;

  // Line of sight along a 3D segment, for the answers the vertical surfaces decide: the
  // segment's ground track walks the same cells, and where it crosses a surface's segment
  // the segment's height there says hit or miss. kBlocked and kClear are certain by a
  // margin: no crossing near a surface's edges, its height limits or the segment's ends,
  // and neither end above or below an object. Everything else is kUndecided -- a segment
  // through an object's lid and floor (the only surfaces that are not vertical), a
  // near-vertical one, a grazing one -- for a caster that sees the lids
  // (CollisionWorld::LineOfSight asks Bullet). The margin, per surface, is kSightMarginM
  // plus twice the edge tolerance of Bullet's triangle test (1e-4 of the triangle's size,
  // btTriangleRaycastCallback), scaled by the segment's slope where a lid's edge is
  // concerned, so that Bullet answers every ray this decides the same way.
  enum class Sight { kClear, kBlocked, kUndecided };
  static constexpr double kSightMarginM = 1e-3;
  Sight LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner) const;

  size_t segment_count() const { return segments_.size(); }
  Eigen::Vector2i cells() const { return {nx_, ny_}; }

 private:
  struct Segment {
    Eigen::Vector2d a, e;  // from a to a + e
    double z_lo, z_hi;
    int owner;
    double margin;  // LineOfSight's
    double length;  // |e|
  };
  struct Footprint {  // an object's: p is inside when normal[i] . p > offset[i] for every edge i
    Eigen::Vector2d normal[4];  // unit, inwards (zero for an edge of no length)
    double offset[4];
    int owner;
    double margin;
    Eigen::Vector2d lo, hi;  // its box
  };
  void TestCell(int cell, const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double height, double length,
                int ignore_owner, Hit* best) const;
  // Calls visit(cell, t_exit) for each cell the ray crosses, in order, until it returns false.
  template <class Visit>
  void Walk(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double length, Visit visit) const;
  // p inside an object's footprint (other than ignore_owner's), or within its margin of it.
  bool NearFootprint(const Eigen::Vector2d& p, int ignore_owner) const;

  int wall_owner_;
  std::vector<Segment> segments_;
  std::vector<Footprint> footprints_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  // CSR: cell c's segments are items_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int> items_;
  std::vector<int> footprint_start_;  // the same, for the footprints (padded by the margin)
  std::vector<int> footprint_items_;
};

}  // namespace semloc::sim
