// Small planar geometry helpers for validating and rasterising floor plans.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/floor_plan.h"

namespace semloc {

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
// Even-odd rule; the polygon is closed implicitly.
bool InsidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);
// Proper or touching intersection of segments ab and cd.
bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d);

// An object's footprint: the corners of its box in the plane, counter-clockwise.
std::vector<Eigen::Vector2d> Footprint(const MapObject& object);
// Whether segment ab touches or enters a convex polygon.
bool SegmentTouchesPolygon(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                           const std::vector<Eigen::Vector2d>& convex);

// True when p lies inside a closed wall polyline (first point == last), or within
// tolerance_m of any wall (doors and windows sit on walls). For a map_server world
// (world.grid set): p's cell, or a cell within tolerance_m of it, is free.
bool InsideWorld(const FloorPlan& world, const Eigen::Vector2d& p, double tolerance_m = 0.1);

}  // namespace semloc
