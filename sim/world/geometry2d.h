// Small planar geometry helpers for validating and rasterising floor plans.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace semloc::sim {

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
// Even-odd rule; the polygon is closed implicitly.
bool InsidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);
// Proper or touching intersection of segments ab and cd.
bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d);

}  // namespace semloc::sim
