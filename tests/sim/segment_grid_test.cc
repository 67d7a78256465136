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

}  // namespace
}  // namespace semloc::sim
