// The 2D laser caster (sim/world/segment_grid.h): exact against known geometry, the
// height intervals of walls and objects respected, and beam for beam the same as Bullet's
// ranges on every shipped scenario up to Bullet's own single-precision error and edge
// tolerance.
#include "sim/world/segment_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "core/angles.h"
#include "sim/motion/trajectory.h"
#include "sim/sensors/feature_model.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::sim {
namespace {

using Caster = CollisionWorld::Caster;

// Distance from p along (cos a, sin a) to the boundary of [0, w] x [0, h] (p inside).
double RectangleDistance(const Eigen::Vector2d& p, double a, double w, double h) {
  const double c = std::cos(a), s = std::sin(a);
  double d = INFINITY;
  if (c > 0) d = std::min(d, (w - p.x()) / c);
  if (c < 0) d = std::min(d, -p.x() / c);
  if (s > 0) d = std::min(d, (h - p.y()) / s);
  if (s < 0) d = std::min(d, -p.y() / s);
  return d;
}

TEST(SegmentGrid, ExactInARoomWhereBulletIsOffByItsFloatError) {
  FloorPlan plan;
  plan.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  const SegmentGrid grid(plan, CollisionWorld::kWall);
  const CollisionWorld world(plan);
  EXPECT_EQ(grid.segment_count(), 4u);
  double bullet_worst = 0;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(5, 3), Eigen::Vector2d(0.3, 7.9), Eigen::Vector2d(9.99, 0.01)}) {
    for (int i = 0; i < 3600; ++i) {
      const double a = i * kPi / 1800 + 1e-4;
      const double truth = RectangleDistance(p, a, 10, 8);
      const SegmentGrid::Hit h = grid.Cast(p, {std::cos(a), std::sin(a)}, 0.3, 30, CollisionWorld::kIgnoreNone);
      ASSERT_TRUE(h.hit);
      EXPECT_NEAR(h.distance, truth, 1e-12 * (1 + truth)) << p.transpose() << " " << a;
      EXPECT_EQ(h.owner, CollisionWorld::kWall);
      const Eigen::Vector3d from(p.x(), p.y(), 0.3), to = from + 30 * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      bullet_worst = std::max(bullet_worst, std::abs(world.CastRay(from, to, CollisionWorld::kIgnoreNone,
                                                                   Caster::kBullet).distance - truth));
    }
  }
  // Bullet's single-precision triangle test: measurably off, within LaserModel's test bound.
  EXPECT_GT(bullet_worst, 1e-7);
  EXPECT_LT(bullet_worst, 2e-4);
}

TEST(SegmentGrid, RangeLimitHeightsAndIgnoredOwner) {
  FloorPlan plan;
  plan.walls.push_back({{{0, 0}, {20, 0}, {20, 4}, {0, 4}, {0, 0}}, 2.5});
  plan.walls.push_back({{{12, 0}, {12, 4}}, 0.5});  // a low wall across the room at x = 12
  MapObject table{"table", 5, 2, 0.0, 0.0, {1.0, 2.0, 0.75}};  // x in [4.5, 5.5]
  MapObject board{"board", 8, 2, 1.0, 0.0, {0.2, 2.0, 1.0}};   // z in [1, 2], x in [7.9, 8.1]
  plan.objects = {table, board};
  const CollisionWorld world(plan);
  const Eigen::Vector3d dir(1, 0, 0);
  auto cast = [&](double z, double length, int ignore) {
    const Eigen::Vector3d from(1, 2, z);
    return world.CastRay(from, from + length * dir, ignore);
  };
  EXPECT_NEAR(cast(0.3, 30, CollisionWorld::kIgnoreNone).distance, 3.5, 1e-12);  // the table's side
  EXPECT_EQ(cast(0.3, 30, CollisionWorld::kIgnoreNone).owner, 0);
  EXPECT_NEAR(cast(0.3, 30, 0).distance, 11.0, 1e-12);     // the table ignored: the low wall
  EXPECT_NEAR(cast(1.5, 30, CollisionWorld::kIgnoreNone).distance, 6.9, 1e-12);  // over the table: the board
  EXPECT_EQ(cast(1.5, 30, CollisionWorld::kIgnoreNone).owner, 1);
  EXPECT_NEAR(cast(2.2, 30, CollisionWorld::kIgnoreNone).distance, 19.0, 1e-12);  // over both: the far wall
  EXPECT_FALSE(cast(2.6, 30, CollisionWorld::kIgnoreNone).hit);  // over every wall
  EXPECT_FALSE(cast(0.3, 3.5, CollisionWorld::kIgnoreNone).hit);  // ends exactly at the table: no hit, as Bullet
  EXPECT_TRUE(cast(0.3, 3.5 + 1e-9, CollisionWorld::kIgnoreNone).hit);
  // Starting outside the walls, the ray enters the grid and meets the outer wall.
  const Eigen::Vector3d outside(-5, 2, 0.3);
  EXPECT_NEAR(world.CastRay(outside, outside + 30 * dir).distance, 5.0, 1e-12);
  EXPECT_THROW(world.CastRay(outside, outside + Eigen::Vector3d(1, 0, 0.1), -2, Caster::kPlanar),
               std::invalid_argument);
}

// A line of sight in a room with a table (lid at 0.75 m), a board on the wall and a low
// wall: what the vertical surfaces decide, and what they leave to Bullet.
TEST(SegmentGridSight, DecidesWhatTheSidesDecideAndLeavesTheLidsToBullet) {
  using Sight = SegmentGrid::Sight;
  FloorPlan plan;
  plan.walls.push_back({{{0, 0}, {20, 0}, {20, 4}, {0, 4}, {0, 0}}, 2.5});
  plan.walls.push_back({{{12, 0}, {12, 4}}, 0.5});                     // a low wall across at x = 12
  plan.objects = {MapObject{"table", 5, 2, 0.0, 0.0, {1.0, 2.0, 0.75}},  // x in [4.5, 5.5], y in [1, 3]
                  MapObject{"board", 8, 2, 1.0, 0.0, {0.2, 2.0, 1.0}}};   // z in [1, 2]
  const SegmentGrid grid(plan, CollisionWorld::kWall);
  const CollisionWorld world(plan);
  auto sight = [&](Eigen::Vector3d a, Eigen::Vector3d b, int ignore = CollisionWorld::kIgnoreNone) {
    const Sight s = grid.LineOfSight(a, b, ignore);
    // Whatever the grid decides, Bullet agrees; kAuto is Bullet's answer either way.
    const bool bullet = world.LineOfSight(a, b, ignore, CollisionWorld::Caster::kBullet);
    EXPECT_EQ(world.LineOfSight(a, b, ignore), bullet) << a.transpose() << " -> " << b.transpose();
    if (s != Sight::kUndecided) {
      EXPECT_EQ(s == Sight::kClear, bullet) << a.transpose() << " -> " << b.transpose();
    }
    return s;
  };
  EXPECT_EQ(sight({1, 2, 1.2}, {7, 2, 0.9}), Sight::kClear);     // over the table, under the board
  EXPECT_EQ(sight({1, 2, 0.5}, {7, 2, 0.5}), Sight::kBlocked);   // through the table's sides
  EXPECT_EQ(sight({1, 2, 0.5}, {7, 2, 0.5}, 0), Sight::kClear);  // the table ignored
  EXPECT_EQ(sight({1, 2, 1.2}, {10, 2, 1.2}), Sight::kBlocked);  // the board
  EXPECT_EQ(sight({1, 2, 1.2}, {15, 2, 0.3}), Sight::kBlocked);  // the low wall (under the board)
  EXPECT_EQ(sight({1, 2, 2.2}, {15, 2, 2.2}), Sight::kClear);    // over all of them
  EXPECT_EQ(sight({1, 2, 1.2}, {11.9, 1, 0.3}), Sight::kClear);  // over the table, under the board
  // Down through the board's lid and out through its floor: the sides alone cannot tell.
  EXPECT_EQ(sight({7.8, 2, 4}, {8.2, 2, -1}), Sight::kUndecided);
  EXPECT_FALSE(world.LineOfSight({7.8, 2, 4}, {8.2, 2, -1}));
  // Ending inside the table, in through its lid: undecided, and Bullet sees the lid.
  EXPECT_EQ(sight({4, 2, 1.5}, {5, 2, 0.5}), Sight::kUndecided);
  EXPECT_FALSE(world.LineOfSight({4, 2, 1.5}, {5, 2, 0.5}));
  EXPECT_TRUE(world.LineOfSight({1, 2, 1.2}, {5, 2, 0.8}));  // ending above it
  // Grazing the board's bottom edge (z = 1 at x = 7.9), and a vertical segment.
  EXPECT_EQ(sight({1, 2, 1.0}, {10, 2, 1.0}), Sight::kUndecided);
  EXPECT_EQ(sight({2, 2, 0.2}, {2, 2, 2.0}), Sight::kUndecided);
}

// The corners of the world's vertical surfaces: the walls' vertices and the objects'
// footprints.
std::vector<Eigen::Vector2d> Corners(const FloorPlan& plan) {
  std::vector<Eigen::Vector2d> out;
  for (const Wall& w : plan.walls) out.insert(out.end(), w.points.begin(), w.points.end());
  for (const MapObject& o : plan.objects)
    for (int i = 0; i < 4; ++i) out.push_back(CollisionWorld::Corners(o)[i].head<2>());
  return out;
}

// Every shipped scenario: a laser scan every second along the scenario's walk, each beam
// cast by both casters. They agree to Bullet's float error (under 1e-3 m: it grows with the
// range and the coordinates, and as the beam meets the wall more obliquely), but for beams that graze a
// corner: Bullet's triangle test accepts a hit up to 1e-4 of the triangle's size outside
// its edges (btTriangleRaycastCallback's edge_tolerance), so it catches a beam that
// passes just beside a corner -- a board's end, or the vertex two diagonal cells of an
// occupancy grid share -- and the exact caster goes on to the surface behind. Each such
// beam is checked to be one: a hit point lies within 1 mm of a corner, and Bullet's is the
// nearer.
TEST(SegmentGrid, SameRangesAsBulletOnEveryShippedScenarioButWhereBulletGrazesACorner) {
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SEMLOC_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const Scenario s = LoadScenario(entry.path().string());
    const FloorPlan sensed = SensedWorld(s);
    const CollisionWorld world(sensed);
    const std::vector<Eigen::Vector2d> corners = Corners(sensed);
    const Trajectory walk(s.trajectory, s.duration_s);
    const LaserModel laser(s.sensors.laser, 1);
    const double range = s.sensors.laser.range_max_m, height = s.sensors.laser.height_m;
    long beams = 0, grazing = 0;
    double worst = 0;
    for (double t = 0; t < s.duration_s; t += 1.0) {
      const MotionState m = walk.At(t);
      const Eigen::Vector3d from(m.position.x(), m.position.y(), height);
      for (int i = 0; i < s.sensors.laser.beams; ++i, ++beams) {
        const double a = m.yaw + laser.angle_min() + i * laser.angle_increment();
        const Eigen::Vector3d to = from + range * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
        const auto bullet = world.CastRay(from, to, CollisionWorld::kIgnoreNone, Caster::kBullet);
        const auto planar = world.CastRay(from, to, CollisionWorld::kIgnoreNone, Caster::kPlanar);
        if (!bullet.hit && !planar.hit) continue;
        const double diff = bullet.hit && planar.hit ? std::abs(bullet.distance - planar.distance) : INFINITY;
        // Two coincident surfaces (an object flush with a wall) may be told apart either
        // way, so the owner is not compared.
        if (diff < 1e-5) {
          worst = std::max(worst, diff);
          continue;
        }
        double nearest = INFINITY;  // from the corners to either hit point
        for (const Eigen::Vector2d& c : corners) {
          if (bullet.hit) nearest = std::min(nearest, (c - bullet.point.head<2>()).norm());
          if (planar.hit) nearest = std::min(nearest, (c - planar.point.head<2>()).norm());
        }
        if (nearest < 1e-3) {
          ++grazing;
          ASSERT_TRUE(bullet.hit) << entry.path().filename() << " t " << t << " beam " << i << ": Bullet missed";
          EXPECT_LT(bullet.distance, (planar.hit ? planar.distance : range) + 1e-3);
          continue;
        }
        // Away from corners only the float error remains; it grows with the range and
        // the coordinates, and as the beam meets the surface more obliquely.
        EXPECT_LT(diff, 1e-3) << entry.path().filename() << " t " << t << " beam " << i << ": Bullet "
                              << bullet.distance << " m, exact " << planar.distance << " m";
        worst = std::max(worst, diff);
      }
    }
    std::printf("%s: %ld beams, worst |bullet - exact| %.2g m away from corners, %ld within 1 mm of a corner\n",
                entry.path().filename().c_str(), beams, worst, grazing);
    EXPECT_LE(grazing, beams / 1000) << entry.path();
  }
}

// Every shipped scenario: the camera's lines of sight along the walk, to the feature
// points (the object's own faces ignored, as FeatureCamera does) and to the objects'
// sample points (VisibleFraction's), once a second. The grid's answer, Bullet's where it
// is undecided, is Bullet's answer for every one, and the grid decides most of them.
TEST(SegmentGridSight, SameAnswersAsBulletOnEveryShippedScenario) {
  long rays = 0, decided = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SEMLOC_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const Scenario s = LoadScenario(entry.path().string());
    const FloorPlan sensed = SensedWorld(s);
    const CollisionWorld world(sensed);
    const SegmentGrid grid(sensed, CollisionWorld::kWall);
    std::vector<std::pair<Eigen::Vector3d, int>> targets;  // point, owner to ignore
    for (const FeaturePoint& f : GenerateFeaturePoints(sensed, FeatureSpec{}, s.seed)) {
      targets.push_back({f.position, f.owner == CollisionWorld::kWall ? CollisionWorld::kIgnoreNone : f.owner});
    }
    for (size_t k = 0; k < sensed.objects.size(); ++k) {
      const MapObject& o = sensed.objects[k];
      const Eigen::Vector3d centre(o.x, o.y, o.z + o.size.z() / 2);
      targets.push_back({centre, static_cast<int>(k)});
      for (const Eigen::Vector3d& c : CollisionWorld::Corners(o)) targets.push_back({centre + 0.8 * (c - centre), static_cast<int>(k)});
    }
    const Trajectory walk(s.trajectory, s.duration_s);
    long here = 0, here_decided = 0;
    for (double t = 0; t < s.duration_s; t += 1.0) {
      const Eigen::Vector3d cam = walk.At(t).position;
      for (const auto& [point, ignore] : targets) {
        const Eigen::Vector3d d = point - cam;
        const double dist = d.norm();
        if (dist > 12 || dist < 0.1) continue;
        const Eigen::Vector3d to = cam + d * ((dist - 0.02) / dist);
        const bool bullet = world.LineOfSight(cam, to, ignore, Caster::kBullet);
        ASSERT_EQ(world.LineOfSight(cam, to, ignore), bullet)
            << entry.path().filename() << " t " << t << ": " << cam.transpose() << " -> " << to.transpose();
        ++here;
        if (grid.LineOfSight(cam, to, ignore) != SegmentGrid::Sight::kUndecided) ++here_decided;
      }
    }
    std::printf("%s: %ld lines of sight, %.1f %% decided by the grid\n", entry.path().filename().c_str(), here,
                100.0 * here_decided / std::max(1L, here));
    rays += here, decided += here_decided;
  }
  EXPECT_GT(rays, 100000);
  EXPECT_GT(decided, rays * 9 / 10);
}

}  // namespace
}  // namespace semloc::sim
