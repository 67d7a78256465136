#include "localization/laser/occupancy_grid.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "localization/core/geometry2d.h"

namespace semloc {

Eigen::Vector2d OccupancyGrid::ToGrid(double x, double y) const {
  const double dx = x - origin_x, dy = y - origin_y;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool OccupancyGrid::CellOf(double x, double y, int* cx, int* cy) const {
  const Eigen::Vector2d g = ToGrid(x, y);
  *cx = static_cast<int>(std::floor(g.x() / resolution_m));
  *cy = static_cast<int>(std::floor(g.y() / resolution_m));
  return Contains(*cx, *cy);
}

Eigen::Vector2d OccupancyGrid::CellCentre(int cx, int cy) const {
  const double gx = (cx + 0.5) * resolution_m, gy = (cy + 0.5) * resolution_m;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  return {origin_x + c * gx - s * gy, origin_y + s * gx + c * gy};
}

OccupancyGrid RasterizeFloorPlan(const FloorPlan& plan, double resolution_m, double scan_height_m, double margin_m) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Wall& w : plan.walls)
    for (const auto& p : w.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (!std::isfinite(lo.x())) lo = hi = Eigen::Vector2d::Zero();
  OccupancyGrid g;
  g.resolution_m = resolution_m;
  g.origin_x = lo.x() - margin_m;
  g.origin_y = lo.y() - margin_m;
  g.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin_m) / resolution_m));
  g.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin_m) / resolution_m));
  // Drawn in an image whose pixel (col, row) is cell (cx, cy); 8 fractional bits.
  constexpr int kShift = 8;
  const double scale = (1 << kShift) / resolution_m;
  auto pixel = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - g.origin_x) * scale - (1 << kShift) / 2.0)),
                     static_cast<int>(std::lround((p.y() - g.origin_y) * scale - (1 << kShift) / 2.0)));
  };
  cv::Mat occupied(g.height, g.width, CV_8U, cv::Scalar(0));
  for (const Wall& w : plan.walls) {
    if (w.height_m < scan_height_m) continue;
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      cv::line(occupied, pixel(w.points[i]), pixel(w.points[i + 1]), cv::Scalar(255), 1, cv::LINE_8, kShift);
    }
  }
  for (const MapObject& o : plan.objects) {
    if (scan_height_m < o.z || scan_height_m > o.z + o.size.z()) continue;
    const double c = std::cos(o.yaw), s = std::sin(o.yaw), hx = o.size.x() / 2, hy = o.size.y() / 2;
    std::vector<cv::Point> corners;
    for (const auto& [a, b] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
      corners.push_back(pixel({o.x + c * a - s * b, o.y + s * a + c * b}));
    }
    cv::fillConvexPoly(occupied, corners, cv::Scalar(255), cv::LINE_8, kShift);
    cv::polylines(occupied, corners, true, cv::Scalar(255), 1, cv::LINE_8, kShift);
  }
  g.cells.assign(static_cast<size_t>(g.width) * g.height, OccupancyGrid::kUnknown);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      int8_t& cell = g.cells[static_cast<size_t>(cy) * g.width + cx];
      if (occupied.at<uint8_t>(cy, cx)) {
        cell = OccupancyGrid::kOccupied;
      } else if (InsideWorld(plan, g.CellCentre(cx, cy), 0.0)) {
        cell = OccupancyGrid::kFree;
      }
    }
  }
  return g;
}

}  // namespace semloc
