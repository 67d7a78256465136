// An occupancy grid in ROS map_server's conventions: cell (0, 0) is the lower-left cell,
// `origin` is the world pose (x, y, yaw) of its lower-left corner, rows go up (+y of the
// grid frame). Values: kFree, kOccupied, kUnknown. The laser MCL and the relocation CNN
// use it; RasterizeFloorPlan makes one from a scenario's walls and objects.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/floor_plan.h"

namespace semloc {

struct OccupancyGrid {
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;
  static constexpr int8_t kUnknown = -1;

  double resolution_m = 0.05;
  double origin_x = 0, origin_y = 0, origin_yaw = 0;
  int width = 0, height = 0;
  std::vector<int8_t> cells;  // row-major, index cy * width + cx

  int8_t at(int cx, int cy) const { return cells[static_cast<size_t>(cy) * width + cx]; }
  bool Contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  // World point -> grid-frame metres (relative to the origin, rotated by -yaw).
  Eigen::Vector2d ToGrid(double x, double y) const;
  // World point -> cell; false when outside the grid (then the cell is clamped to
  // [-1e9, 1e9], -1e9 for a non-finite point).
  bool CellOf(double x, double y, int* cx, int* cy) const;
  Eigen::Vector2d CellCentre(int cx, int cy) const;  // world
};

// Each cell's Euclidean distance, in cells, to the centre of the nearest occupied cell
// (cv::distanceTransform, DIST_MASK_PRECISE), row-major as `cells`; unknown cells are not
// obstacles. Multiply by resolution_m for metres. The likelihood field and the
// clearance of sampled poses both read it.
std::vector<float> ObstacleDistanceCells(const OccupancyGrid& grid);

// Walls, and the footprints of objects that the scan plane at scan_height_m cuts, as
// occupied cells (lines and polygons drawn with OpenCV, sub-pixel exact); cells inside
// the world (geometry2d InsideWorld) otherwise free; the rest unknown. The grid covers
// the walls' bounding box plus margin_m. A map_server world (plan.grid) is its own grid
// (resolution_m and margin_m unused) with the objects the scan plane cuts drawn on top.
OccupancyGrid RasterizeFloorPlan(const FloorPlan& plan, double resolution_m, double scan_height_m,
                                 double margin_m = 0.5);

// The boundary of the occupied cells as wall segments of height_m, in world
// coordinates: every cell edge between an occupied and a not-occupied cell (or the
// grid's border), collinear neighbouring edges merged into one segment. Exact: a ray
// meets these walls where it enters the first occupied cell. (Unknown cells are not
// obstacles.) This is how a map_server map becomes Bullet geometry.
std::vector<Wall> OccupiedBoundaries(const OccupancyGrid& grid, double height_m);

}  // namespace semloc
