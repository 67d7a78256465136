#include "core/occupancy_grid.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/geometry2d.h"

namespace semloc {

std::vector<float> ObstacleDistanceCells(const OccupancyGrid& grid) {
  if (grid.width < 1 || grid.height < 1) return {};
  // distanceTransform measures to the nearest zero pixel: occupied cells are the zeros.
  cv::Mat src(grid.height, grid.width, CV_8U);
  for (int cy = 0; cy < grid.height; ++cy)
    for (int cx = 0; cx < grid.width; ++cx)
      src.at<uint8_t>(cy, cx) = grid.at(cx, cy) == OccupancyGrid::kOccupied ? 0 : 255;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  std::vector<float> out(static_cast<size_t>(grid.width) * grid.height);
  for (int cy = 0; cy < grid.height; ++cy)
    for (int cx = 0; cx < grid.width; ++cx) out[static_cast<size_t>(cy) * grid.width + cx] = dist.at<float>(cy, cx);
  return out;
}

Eigen::Vector2d OccupancyGrid::ToGrid(double x, double y) const {
  const double dx = x - origin_x, dy = y - origin_y;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool OccupancyGrid::CellOf(double x, double y, int* cx, int* cy) const {
  const Eigen::Vector2d g = ToGrid(x, y);
  // Clamped before the cast: a far-away or non-finite point is a cell far off the grid,
  // never an out-of-range conversion (and a caller's cx + dx cannot overflow).
  auto cell = [](double v) {
    const double f = std::floor(v);
    return std::isfinite(f) ? static_cast<int>(std::clamp(f, -1e9, 1e9)) : -1000000000;
  };
  *cx = cell(g.x() / resolution_m);
  *cy = cell(g.y() / resolution_m);
  return Contains(*cx, *cy);
}

Eigen::Vector2d OccupancyGrid::CellCentre(int cx, int cy) const {
  const double gx = (cx + 0.5) * resolution_m, gy = (cy + 0.5) * resolution_m;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  return {origin_x + c * gx - s * gy, origin_y + s * gx + c * gy};
}

namespace {

// Drawings of a grid: pixel (col, row) is cell (cx, cy); points carry kShift fractional bits.
constexpr int kShift = 8;
cv::Point GridPixel(const OccupancyGrid& g, const Eigen::Vector2d& p) {
  const double scale = (1 << kShift) / g.resolution_m;
  const Eigen::Vector2d q = g.ToGrid(p.x(), p.y());
  return cv::Point(static_cast<int>(std::lround(q.x() * scale - (1 << kShift) / 2.0)),
                   static_cast<int>(std::lround(q.y() * scale - (1 << kShift) / 2.0)));
}

// A line on a cell boundary belongs to the cells on both sides: drawn once, it would go
// to whichever side the rounding picks, and the map would stand half a cell off the
// world (a scan's best fit 2.5 cm off in x and y at 5 cm cells). So every line is drawn
// twice, a fraction of a pixel to either side, which marks one cell off a boundary and
// both cells on it.
void DrawLine(cv::Mat* image, cv::Point a, cv::Point b) {
  for (const int d : {-1, 1}) {
    const cv::Point o(d, d);
    cv::line(*image, a + o, b + o, cv::Scalar(255), 1, cv::LINE_8, kShift);
  }
}

// Draws the objects that the scan plane cuts into `occupied`.
void DrawObjects(const std::vector<MapObject>& objects, double scan_height_m, const OccupancyGrid& g,
                 cv::Mat* occupied) {
  auto pixel = [&](const Eigen::Vector2d& p) { return GridPixel(g, p); };
  for (const MapObject& o : objects) {
    if (scan_height_m < o.z || scan_height_m > o.z + o.size.z()) continue;
    std::vector<cv::Point> corners;
    for (const Eigen::Vector2d& p : Footprint(o)) corners.push_back(pixel(p));
    cv::fillConvexPoly(*occupied, corners, cv::Scalar(255), cv::LINE_8, kShift);
    for (size_t i = 0; i < corners.size(); ++i) DrawLine(occupied, corners[i], corners[(i + 1) % corners.size()]);
  }
}

}  // namespace

OccupancyGrid RasterizeFloorPlan(const FloorPlan& plan, double resolution_m, double scan_height_m, double margin_m) {
  if (plan.grid) {
    OccupancyGrid g = *plan.grid;
    cv::Mat occupied(g.height, g.width, CV_8U, cv::Scalar(0));
    DrawObjects(plan.objects, scan_height_m, g, &occupied);
    for (int cy = 0; cy < g.height; ++cy)
      for (int cx = 0; cx < g.width; ++cx)
        if (occupied.at<uint8_t>(cy, cx)) g.cells[static_cast<size_t>(cy) * g.width + cx] = OccupancyGrid::kOccupied;
    return g;
  }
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
  auto pixel = [&](const Eigen::Vector2d& p) { return GridPixel(g, p); };
  cv::Mat occupied(g.height, g.width, CV_8U, cv::Scalar(0));
  for (const Wall& w : plan.walls) {
    if (w.height_m < scan_height_m) continue;
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      DrawLine(&occupied, pixel(w.points[i]), pixel(w.points[i + 1]));
    }
  }
  DrawObjects(plan.objects, scan_height_m, g, &occupied);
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

std::vector<Wall> OccupiedBoundaries(const OccupancyGrid& g, double height_m) {
  auto occ = [&](int cx, int cy) { return g.Contains(cx, cy) && g.at(cx, cy) == OccupancyGrid::kOccupied; };
  const double c = std::cos(g.origin_yaw), s = std::sin(g.origin_yaw), r = g.resolution_m;
  auto world = [&](int gx, int gy) {  // cell corner (gx, gy) in the world
    return Eigen::Vector2d(g.origin_x + c * gx * r - s * gy * r, g.origin_y + s * gx * r + c * gy * r);
  };
  std::vector<Wall> walls;
  auto emit = [&](int x0, int y0, int x1, int y1) {
    Wall w;
    w.points = {world(x0, y0), world(x1, y1)};
    w.height_m = height_m;
    walls.push_back(std::move(w));
  };
  // Horizontal edges: the line y = cy between rows cy - 1 and cy.
  for (int cy = 0; cy <= g.height; ++cy) {
    int run = -1;
    for (int cx = 0; cx <= g.width; ++cx) {
      const bool edge = cx < g.width && occ(cx, cy - 1) != occ(cx, cy);
      if (edge && run < 0) run = cx;
      if (!edge && run >= 0) emit(run, cy, cx, cy), run = -1;
    }
  }
  // Vertical edges: the line x = cx between columns cx - 1 and cx.
  for (int cx = 0; cx <= g.width; ++cx) {
    int run = -1;
    for (int cy = 0; cy <= g.height; ++cy) {
      const bool edge = cy < g.height && occ(cx - 1, cy) != occ(cx, cy);
      if (edge && run < 0) run = cy;
      if (!edge && run >= 0) emit(cx, run, cx, cy), run = -1;
    }
  }
  return walls;
}

}  // namespace semloc
