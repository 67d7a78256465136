#include "core/geometry2d.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/occupancy_grid.h"

namespace semloc {

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

bool InsidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& poly) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

namespace {
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}
}  // namespace

bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& d) {
  const double d1 = Cross(c, d, a), d2 = Cross(c, d, b), d3 = Cross(a, b, c), d4 = Cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(c, d, a)) || (d2 == 0 && on(c, d, b)) || (d3 == 0 && on(a, b, c)) ||
         (d4 == 0 && on(a, b, d));
}

std::vector<Eigen::Vector2d> Footprint(const MapObject& o) {
  const double c = std::cos(o.yaw), s = std::sin(o.yaw), hx = o.size.x() / 2, hy = o.size.y() / 2;
  std::vector<Eigen::Vector2d> corners;
  for (const auto& [a, b] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
    corners.emplace_back(o.x + c * a - s * b, o.y + s * a + c * b);
  }
  return corners;
}

bool SegmentTouchesPolygon(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                           const std::vector<Eigen::Vector2d>& convex) {
  for (size_t i = 0; i < convex.size(); ++i)
    if (SegmentsIntersect(a, b, convex[i], convex[(i + 1) % convex.size()])) return true;
  return InsidePolygon(a, convex);  // wholly inside
}

bool InsideWorld(const FloorPlan& world, const Eigen::Vector2d& p, double tolerance_m) {
  if (world.grid) {
    const OccupancyGrid& g = *world.grid;
    int cx, cy;
    g.CellOf(p.x(), p.y(), &cx, &cy);
    // The cells within tolerance_m, clipped to the grid: at most the grid's cells, in
    // 64 bits (a far point or a tiny resolution overflows no index).
    const int64_t r = static_cast<int64_t>(std::min(std::ceil(tolerance_m / g.resolution_m), 4e9));
    const int64_t x0 = std::max<int64_t>(0, cx - r), x1 = std::min<int64_t>(g.width - 1, int64_t{cx} + r);
    const int64_t y0 = std::max<int64_t>(0, cy - r), y1 = std::min<int64_t>(g.height - 1, int64_t{cy} + r);
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t x = x0; x <= x1; ++x)
        if (g.at(static_cast<int>(x), static_cast<int>(y)) == OccupancyGrid::kFree &&
            std::hypot(static_cast<double>(x - cx), static_cast<double>(y - cy)) * g.resolution_m <= tolerance_m + 1e-12)
          return true;
    return false;
  }
  for (const Wall& w : world.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i)
      if (DistanceToSegment(p, w.points[i], w.points[i + 1]) <= tolerance_m) return true;
    const bool closed = w.points.size() >= 3 && (w.points.front() - w.points.back()).norm() < 1e-9;
    if (closed && InsidePolygon(p, w.points)) return true;
  }
  return false;
}

}  // namespace semloc
