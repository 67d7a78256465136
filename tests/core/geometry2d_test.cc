// The planar geometry the scenario loader, the rasteriser and the filters' free-space
// tests share, on shapes whose answers are known.
#include "core/geometry2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/angles.h"
#include "core/occupancy_grid.h"

namespace semloc {
namespace {

using V = Eigen::Vector2d;

TEST(Geometry2d, DistanceToSegmentClampsToTheEnds) {
  EXPECT_DOUBLE_EQ(DistanceToSegment({1, 2}, {0, 0}, {4, 0}), 2.0);   // above the middle
  EXPECT_DOUBLE_EQ(DistanceToSegment({-3, 4}, {0, 0}, {4, 0}), 5.0);  // beyond a: to a
  EXPECT_DOUBLE_EQ(DistanceToSegment({7, -4}, {0, 0}, {4, 0}), 5.0);  // beyond b: to b
  EXPECT_DOUBLE_EQ(DistanceToSegment({3, 4}, {1, 1}, {1, 1}), std::hypot(2.0, 3.0));  // a point
}

TEST(Geometry2d, InsidePolygonByTheEvenOddRule) {
  // An L-shaped room: the notch at the top right is outside.
  const std::vector<V> l = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
  EXPECT_TRUE(InsidePolygon({1, 1}, l));
  EXPECT_TRUE(InsidePolygon({1, 3}, l));
  EXPECT_TRUE(InsidePolygon({3, 1}, l));
  EXPECT_FALSE(InsidePolygon({3, 3}, l));
  EXPECT_FALSE(InsidePolygon({5, 1}, l));
  EXPECT_FALSE(InsidePolygon({-0.1, 2}, l));
}

TEST(Geometry2d, SegmentsIntersectProperlyAndAtTouchingEnds) {
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));    // an X
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {1, 1}, {2, 0}, {3, 1}));   // apart
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));   // parallel
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 0}, {2, 0}, {3, 5}));    // sharing an end
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {4, 0}, {2, 0}, {2, 3}));    // a T
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {4, 0}, {3, 0}, {6, 0}));    // collinear overlap
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));   // collinear apart
}

TEST(Geometry2d, FootprintIsTheTurnedBoxCounterClockwise) {
  MapObject table;
  table.x = 3, table.y = 1, table.yaw = kPi / 2;
  table.size = {2.0, 1.0, 0.7};
  const std::vector<V> f = Footprint(table);
  ASSERT_EQ(f.size(), 4u);
  // Turned by 90 degrees: 1 m along x, 2 m along y, centred at (3, 1).
  double area = 0;
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::abs(f[i].x() - 3), 0.5, 1e-12);
    EXPECT_NEAR(std::abs(f[i].y() - 1), 1.0, 1e-12);
    const V& a = f[i];
    const V& b = f[(i + 1) % 4];
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_NEAR(area / 2, 2.0, 1e-12);  // positive: counter-clockwise
  EXPECT_TRUE(SegmentTouchesPolygon({0, 1}, {6, 1}, f));     // through it
  EXPECT_TRUE(SegmentTouchesPolygon({2.9, 1}, {3.1, 1}, f));  // wholly inside
  EXPECT_FALSE(SegmentTouchesPolygon({0, 3}, {6, 3}, f));    // past it
}

TEST(Geometry2d, InsideWorldOfWallsAndOfAGrid) {
  FloorPlan room;
  room.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  EXPECT_TRUE(InsideWorld(room, {5, 4}));
  EXPECT_FALSE(InsideWorld(room, {11, 4}));
  EXPECT_TRUE(InsideWorld(room, {10.05, 4}));          // within the default 0.1 m of a wall
  EXPECT_FALSE(InsideWorld(room, {10.05, 4}, 0.0));
  // A map_server world: free where its cells are free, whatever its walls.
  auto grid = std::make_shared<OccupancyGrid>();
  grid->resolution_m = 0.5;
  grid->width = 4, grid->height = 2;
  grid->cells = {OccupancyGrid::kFree, OccupancyGrid::kFree, OccupancyGrid::kOccupied, OccupancyGrid::kUnknown,
                 OccupancyGrid::kFree, OccupancyGrid::kFree, OccupancyGrid::kOccupied, OccupancyGrid::kUnknown};
  FloorPlan map;
  map.grid = grid;
  EXPECT_TRUE(InsideWorld(map, {0.25, 0.25}, 0.0));
  EXPECT_FALSE(InsideWorld(map, {1.25, 0.25}, 0.0));   // occupied
  EXPECT_FALSE(InsideWorld(map, {1.75, 0.75}, 0.0));   // unknown
  EXPECT_TRUE(InsideWorld(map, {1.25, 0.25}, 0.5));    // a free cell 0.5 m away
  EXPECT_FALSE(InsideWorld(map, {-3.0, 0.25}, 0.5));   // off the grid
  // Far away or not finite: off the grid, with no out-of-range cell index (UBSan found
  // a signed overflow here for x = 2147483648).
  EXPECT_FALSE(InsideWorld(map, {2147483648.0, 0.3}, 0.5));
  EXPECT_FALSE(InsideWorld(map, {-1e300, 0.3}, 0.5));
  EXPECT_FALSE(InsideWorld(map, {NAN, 0.3}, 0.5));
  int cx, cy;
  EXPECT_FALSE(grid->CellOf(1e300, 0.25, &cx, &cy));
  EXPECT_EQ(cx, 1000000000);
  EXPECT_EQ(cy, 0);
  EXPECT_FALSE(grid->CellOf(NAN, 0.25, &cx, &cy));
  EXPECT_EQ(cx, -1000000000);
  // A tolerance far larger than the grid visits the grid's cells only.
  EXPECT_TRUE(InsideWorld(map, {1e6, 0.25}, 2e6));
}

}  // namespace
}  // namespace semloc
