#include "sim/sensors/laser_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"

namespace semloc::sim {
namespace {

FloorPlan EmptyRoom() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  return p;
}

TEST(LaserModel, RangesEqualAnalyticWallDistances) {
  const FloorPlan plan = EmptyRoom();
  const CollisionWorld world(plan);
  LaserSpec spec;  // UTM-30LX: 270 deg, 1081 beams
  const LaserModel laser(spec, 1);
  const Eigen::Vector3d pose(5.0, 3.0, 0.3);
  const auto ranges = laser.TrueRanges(world, pose);
  ASSERT_EQ(ranges.size(), 1081u);
  for (int i = 0; i < 1081; i += 7) {
    const double a = pose.z() + laser.angle_min() + i * laser.angle_increment();
    const double c = std::cos(a), s = std::sin(a);
    // distance to the rectangle's boundary along (c, s)
    double d = INFINITY;
    if (c > 1e-12) d = std::min(d, (10 - pose.x()) / c);
    if (c < -1e-12) d = std::min(d, -pose.x() / c);
    if (s > 1e-12) d = std::min(d, (8 - pose.y()) / s);
    if (s < -1e-12) d = std::min(d, -pose.y() / s);
    EXPECT_NEAR(ranges[i], d, 1e-6) << "beam " << i;  // exact but for the float it is stored in
  }
  EXPECT_NEAR(ranges[540], 5.0 / std::cos(0.3), 1e-6);  // straight ahead
}

TEST(LaserModel, NoReturnBeyondRangeAndNoiseStatistics) {
  const FloorPlan plan = EmptyRoom();
  const CollisionWorld world(plan);
  LaserSpec spec;
  spec.range_max_m = 4.5;
  spec.dropout_prob = 0.1;
  spec.short_return_prob = 0.05;
  LaserModel laser(spec, 3);
  const Eigen::Vector3d pose(5.0, 4.0, 0.0);
  const auto truth = laser.TrueRanges(world, pose);
  EXPECT_FLOAT_EQ(truth[540], 4.5f);  // east wall at 5 m: beyond range -> no return
  long dropouts = 0, shorts = 0, hits = 0;
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int k = 0; k < 200; ++k) {
    const LaserScan scan = laser.Scan(world, pose, k * 0.1);
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      if (truth[i] >= spec.range_max_m) {
        EXPECT_FLOAT_EQ(scan.ranges[i], 4.5f);
        continue;
      }
      ++hits;
      const double e = scan.ranges[i] - truth[i];
      if (scan.ranges[i] >= spec.range_max_m) ++dropouts;
      else if (e < -0.05) ++shorts;
      else sum += e, sum2 += e * e, ++n;
    }
  }
  EXPECT_NEAR(double(dropouts) / hits, 0.1, 0.01);
  EXPECT_NEAR(double(shorts) / hits, 0.05, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n) / spec.sigma_m, 1.0, 0.05);
  EXPECT_NEAR(sum / n, 0.0, 1e-3);
}

}  // namespace
}  // namespace semloc::sim
