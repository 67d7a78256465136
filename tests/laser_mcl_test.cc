#include "localization/laser/laser_mcl.h"

#include <gtest/gtest.h>

#include <cmath>

#include "localization/core/angles.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc {
namespace {

// A laser with the default spec, its scan plane at 0.3 m (that of the rasterised grids).
sim::LaserModel ScanPlaneLaser(uint64_t seed) {
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  return sim::LaserModel(spec, seed);
}

class LaserMclTest : public ::testing::Test {
 protected:
  sim::Scenario room_ = sim::ParseScenario(semloc::testing::RoomScenarioYaml(), "room.yaml");
  OccupancyGrid grid_ = RasterizeFloorPlan(room_.world, 0.05, 0.3);
};

TEST_F(LaserMclTest, RasterisedGridHasWallsFreeSpaceAndCutObjects) {
  EXPECT_EQ(grid_.width, static_cast<int>(std::ceil(11.0 / 0.05)));
  EXPECT_EQ(grid_.height, static_cast<int>(std::ceil(9.0 / 0.05)));
  auto value = [&](double x, double y) {
    int cx, cy;
    EXPECT_TRUE(grid_.CellOf(x, y, &cx, &cy));
    return grid_.at(cx, cy);
  };
  EXPECT_EQ(value(5.0, 0.01), OccupancyGrid::kOccupied);   // the wall y = 0
  EXPECT_EQ(value(10.01, 6.0), OccupancyGrid::kOccupied);  // x = 10 (the cell [10, 10.05))
  EXPECT_EQ(value(5.0, 0.2), OccupancyGrid::kFree);
  EXPECT_EQ(value(5.0, -0.3), OccupancyGrid::kUnknown);    // outside
  EXPECT_EQ(value(3.0, 4.0), OccupancyGrid::kOccupied);    // the table (0.75 m tall) at the scan height
  EXPECT_EQ(value(3.55, 4.25), OccupancyGrid::kOccupied);  // near its corner (1.2 x 0.6)
  EXPECT_EQ(value(3.7, 4.4), OccupancyGrid::kFree);
  const OccupancyGrid high = RasterizeFloorPlan(room_.world, 0.05, 1.0);
  int cx, cy;
  ASSERT_TRUE(high.CellOf(3.0, 4.0, &cx, &cy));
  EXPECT_EQ(high.at(cx, cy), OccupancyGrid::kFree);  // a scan above the table misses it
  // Cell geometry round trip, including a rotated origin.
  OccupancyGrid g = grid_;
  g.origin_yaw = 0.3;
  ASSERT_TRUE(g.CellOf(g.CellCentre(17, 23).x(), g.CellCentre(17, 23).y(), &cx, &cy));
  EXPECT_EQ(cx, 17);
  EXPECT_EQ(cy, 23);
}

TEST_F(LaserMclTest, LikelihoodFieldDistancesAndScoresFollowTheGeometry) {
  const LikelihoodField field(grid_, {});
  int cx, cy;
  ASSERT_TRUE(grid_.CellOf(5.0, 1.0, &cx, &cy));  // 1 m from the wall y = 0, far from objects
  EXPECT_NEAR(field.DistanceM(cx, cy), 1.0, 0.06);
  ASSERT_TRUE(grid_.CellOf(1.52, 6.0, &cx, &cy));  // 1.5 m from x = 0
  EXPECT_NEAR(field.DistanceM(cx, cy), 1.5, 0.06);
  // Noise-free ranges from a known pose score best at that pose.
  const sim::CollisionWorld world(room_.world);
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  const sim::LaserModel laser(spec, 1);
  const Eigen::Vector3d pose(6.0, 5.0, 0.7);
  const std::vector<float> r = laser.TrueRanges(world, pose);
  std::vector<float> ex, ey;
  for (size_t k = 0; k < r.size(); k += 10) {
    if (r[k] >= spec.range_max_m) continue;
    const double a = laser.angle_min() + k * laser.angle_increment();
    ex.push_back(static_cast<float>(r[k] * std::cos(a)));
    ey.push_back(static_cast<float>(r[k] * std::sin(a)));
  }
  const int n = static_cast<int>(ex.size());
  const double at_truth = field.LogLikelihood(pose.x(), pose.y(), pose.z(), ex.data(), ey.data(), n);
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0, -0.3, 0), Eigen::Vector3d(0, 0, 0.1)}) {
    EXPECT_GT(at_truth, field.LogLikelihood(pose.x() + d.x(), pose.y() + d.y(), pose.z() + d.z(), ex.data(),
                                            ey.data(), n) + 5);
  }
  // Every endpoint within a cell of the wall: each scores near the peak log p(0).
  const double peak = std::log(0.95 / (std::sqrt(2 * kPi) * 0.2) + 0.05 / 30);
  EXPECT_GT(at_truth / n, peak - 0.1);
  EXPECT_LE(at_truth / n, peak + 1e-6);
}

TEST_F(LaserMclTest, GlobalInitialisationConvergesInAnAsymmetricRoom) {
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(3);
  LaserMclOptions options;
  options.particles = 5000;
  LaserMcl mcl(grid_, options);
  mcl.InitializeUniform();
  // The robot turns in place at (7.5, 5.5): odometry reports the turn.
  const Eigen::Vector2d p(7.5, 5.5);
  OdomSample previous{0, 0, 0, 0};
  for (int k = 0; k < 40; ++k) {
    const double yaw = 0.4 + 0.1 * k;
    const OdomSample now{k * 0.1, 0, 0, 0.1 * k};
    if (k > 0) mcl.PredictOdometry(previous, now);
    previous = now;
    ASSERT_TRUE(mcl.Update(laser.Scan(world, {p.x(), p.y(), yaw}, k * 0.1)));
    mcl.ResampleIfNeeded();
  }
  const PoseEstimate e = mcl.Estimate();
  const double yaw = 0.4 + 0.1 * 39;
  EXPECT_LT(std::hypot(e.x - p.x(), e.y - p.y()), 0.15) << e.x << " " << e.y;
  EXPECT_LT(std::abs(AngleDiff(e.theta, yaw)), 0.05);
}

TEST_F(LaserMclTest, SeedingAroundAPoseKeepsParticlesInTheRadiusAndWindow) {
  LaserMclOptions options;
  options.particles = 4000;
  LaserMcl mcl(grid_, options);
  mcl.InitializeAround(6.0, 5.0, 3.0, 2.0, 0.3);
  int outside = 0;
  double mean_r2 = 0;
  for (int i = 0; i < mcl.size(); ++i) {
    const double r2 = std::pow(mcl.x()[i] - 6.0, 2) + std::pow(mcl.y()[i] - 5.0, 2);
    mean_r2 += r2 / mcl.size();
    outside += r2 > 4.0 + 1e-9 || std::abs(AngleDiff(mcl.theta()[i], 3.0)) > 0.3 + 1e-9;
  }
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(mean_r2, 2.0, 0.15);  // uniform over a disc of radius R: E[r^2] = R^2 / 2
}

TEST_F(LaserMclTest, ResampleToKeepsTheWeightedParticlesAtAnyCount) {
  // 20 000 particles in two clouds, 500 kept: the count changes, weights are uniform
  // again and the kept particles come from the clouds in proportion to their weight.
  LaserMclOptions options;
  options.particles = 20000;
  LaserMcl mcl(grid_, options);
  mcl.InitializeAround({PoseHypothesis{3.0, 3.0, 0.0, 1.0}, PoseHypothesis{8.0, 6.0, 2.0, 1.0}}, 0.5, 0.1);
  std::vector<double> mass(2, 0);
  for (int i = 0; i < mcl.size(); ++i) mass[mcl.x()[i] < 5.5 ? 0 : 1] += 1.0 / mcl.size();
  mcl.ResampleTo(500);
  ASSERT_EQ(mcl.size(), 500);
  EXPECT_EQ(mcl.weights().size(), 500u);
  EXPECT_DOUBLE_EQ(mcl.weights()[123], 1.0 / 500);
  int first = 0;
  for (int i = 0; i < mcl.size(); ++i) first += mcl.x()[i] < 5.5;
  EXPECT_NEAR(first, 500 * mass[0], 45);  // the clouds' particles are interleaved: 4 sd of a binomial
  for (int i = 0; i < mcl.size(); ++i) {
    EXPECT_TRUE(std::hypot(mcl.x()[i] - 3.0, mcl.y()[i] - 3.0) <= 0.5 + 1e-9 ||
                std::hypot(mcl.x()[i] - 8.0, mcl.y()[i] - 6.0) <= 0.5 + 1e-9);
  }
  // The filter goes on at its new size.
  LaserScan scan;
  scan.angle_min = -1.0;
  scan.angle_increment = 0.05;
  scan.range_max = 30;
  scan.ranges.assign(41, 2.0f);
  EXPECT_TRUE(mcl.Update(scan));
  EXPECT_EQ(mcl.size(), 500);
  EXPECT_THROW(mcl.ResampleTo(0), std::invalid_argument);
}

TEST(ApplyOdometry, MovesAPoseByTheOdometrysRelativeMotionInItsOwnFrame) {
  // The odometry drove 1 m forward and turned 0.5 rad (its own frame starts turned by
  // pi/2); a pose facing +y at (1, 2) therefore ends 1 m further along +y, turned 0.5.
  const OdomSample from{0.0, 5.0, 5.0, kPi / 2}, to{1.0, 5.0, 6.0, kPi / 2 + 0.5};
  const PoseHypothesis moved = ApplyOdometry({1.0, 2.0, kPi / 2, 0.3}, from, to);
  EXPECT_NEAR(moved.x, 1.0, 1e-12);
  EXPECT_NEAR(moved.y, 3.0, 1e-12);
  EXPECT_NEAR(moved.theta, kPi / 2 + 0.5, 1e-12);
  EXPECT_EQ(moved.weight, 0.3);
  // Sideways motion in the odometry frame is sideways in the pose's frame; turning in
  // place only turns (and wraps).
  const PoseHypothesis side = ApplyOdometry({0.0, 0.0, 0.0, 1.0}, {0.0, 0.0, 0.0, 0.0}, {1.0, 0.0, 2.0, 0.0});
  EXPECT_NEAR(side.y, 2.0, 1e-12);
  const PoseHypothesis turned = ApplyOdometry({4.0, 4.0, 3.0, 1.0}, {0.0, 1.0, 1.0, 0.0}, {1.0, 1.0, 1.0, 0.5});
  EXPECT_NEAR(turned.x, 4.0, 1e-12);
  EXPECT_NEAR(turned.theta, 3.5 - 2 * kPi, 1e-12);
}

TEST_F(LaserMclTest, SeedingAroundSeveralHypothesesSharesParticlesByWeight) {
  LaserMclOptions options;
  options.particles = 4000;
  LaserMcl mcl(grid_, options);
  const std::vector<PoseHypothesis> h = {{3.0, 3.0, 0.5, 3.0}, {8.0, 6.0, -2.0, 1.0}};  // 75 % / 25 %
  mcl.InitializeAround(h, 1.0, 0.2);
  int first = 0, second = 0;
  for (int i = 0; i < mcl.size(); ++i) {
    for (size_t k = 0; k < h.size(); ++k) {
      if (std::hypot(mcl.x()[i] - h[k].x, mcl.y()[i] - h[k].y) <= 1.0 + 1e-9 &&
          std::abs(AngleDiff(mcl.theta()[i], h[k].theta)) <= 0.2 + 1e-9) {
        ++(k == 0 ? first : second);
      }
    }
  }
  EXPECT_EQ(first + second, mcl.size());  // every particle in the window of one of them
  // Binomial(4000, 0.75): sd 27; 5 sd.
  EXPECT_NEAR(first, 3000, 140);
  // Only a share moves; one hypothesis is exactly the single-pose call.
  LaserMcl a(grid_, options), b(grid_, options);
  a.InitializeAround(6.0, 5.0, 3.0, 2.0, 0.3, 0.5);
  b.InitializeAround({PoseHypothesis{6.0, 5.0, 3.0, 0.2}}, 2.0, 0.3, 0.5);
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.theta(), b.theta());
  EXPECT_THROW(mcl.InitializeAround(std::vector<PoseHypothesis>{}, 1.0, 0.2), std::invalid_argument);
  EXPECT_THROW(mcl.InitializeAround({PoseHypothesis{3.0, 3.0, 0.0, 0.0}}, 1.0, 0.2), std::invalid_argument);
}

TEST_F(LaserMclTest, ScanLogLikelihoodIsWhatUpdateWeighsParticlesBy) {
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(5);
  LaserMclOptions options;
  options.particles = 300;
  LaserMcl mcl(grid_, options);
  mcl.InitializeAround(6.0, 5.0, 0.7, 0.5, 0.2);
  const LaserScan scan = laser.Scan(world, {6.0, 5.0, 0.7}, 0.0);
  std::vector<double> ll(mcl.size());
  for (int i = 0; i < mcl.size(); ++i) ll[i] = mcl.ScanLogLikelihood(scan, mcl.x()[i], mcl.y()[i], mcl.theta()[i]);
  ASSERT_TRUE(mcl.Update(scan));
  for (int i = 1; i < mcl.size(); ++i)
    EXPECT_NEAR(std::log(mcl.weights()[i] / mcl.weights()[0]), ll[i] - ll[0], 1e-6) << i;
  // The truth explains its own scan better than a pose 0.3 m off; no valid beam: NaN.
  EXPECT_GT(mcl.ScanLogLikelihood(scan, 6.0, 5.0, 0.7), mcl.ScanLogLikelihood(scan, 6.3, 5.0, 0.7) + 1);
  LaserScan empty = scan;
  empty.ranges.assign(empty.ranges.size(), NAN);
  EXPECT_TRUE(std::isnan(mcl.ScanLogLikelihood(empty, 6.0, 5.0, 0.7)));
}

// Two 6 x 5 m rooms side by side that differ only by a cabinet in the west one: a
// place in one and the same place in the other are look-alikes.
class MixtureTest : public ::testing::Test {
 protected:
  static std::string Yaml() {
    std::string y = semloc::testing::RoomScenarioYaml();
    const size_t from = y.find("world:"), to = y.find("trajectory:");
    y.replace(y.find("[[1, 1], [9, 1], [9, 7], [1, 7]]"), 32, "[[1, 1], [5, 1], [5, 4], [1, 4]]");
    return y.replace(from, to - from, R"(world:
  walls:
    - {points: [[0, 0], [12, 0], [12, 5], [0, 5], [0, 0]], height: 3.0}
    - {points: [[6, 0], [6, 5]], height: 3.0}
  objects:
    - {class: cabinet, x: 0.5, y: 4.4, yaw: 0.0, size: [0.8, 0.5, 1.8]}
)");
  }
  sim::Scenario rooms_ = sim::ParseScenario(Yaml(), "rooms.yaml");
  OccupancyGrid grid_ = RasterizeFloorPlan(rooms_.world, 0.05, 0.3);
  const sim::CollisionWorld world_{rooms_.world};

  LaserMclOptions Options(bool mixture) const {
    LaserMclOptions o;
    o.particles = 2000;
    o.mixture.enabled = mixture;
    return o;
  }
  // Turns in place at (3, 2.5) in the west room for `scans` scans.
  void Turn(LaserMcl* mcl, int scans, uint64_t seed) const {
    sim::LaserModel laser = ScanPlaneLaser(seed);
    OdomSample previous{0, 0, 0, 0};
    for (int k = 0; k < scans; ++k) {
      const OdomSample now{k * 0.1, 0, 0, 0.05 * k};
      if (k > 0) mcl->PredictOdometry(previous, now);
      previous = now;
      ASSERT_TRUE(mcl->Update(laser.Scan(world_, {3.0, 2.5, 0.2 + 0.05 * k}, k * 0.1)));
      mcl->ResampleIfNeeded();
    }
  }
};

TEST_F(MixtureTest, EachHypothesisIsAComponentWeighedByItsScanLikelihood) {
  LaserMcl mcl(grid_, Options(true));
  const std::vector<PoseHypothesis> h = {{9.0, 2.5, 0.2, 0.8}, {3.0, 2.5, 0.2, 0.2}};
  mcl.InitializeAround(h, 0.4, 0.1);
  ASSERT_EQ(mcl.components(), 2);
  EXPECT_NEAR(mcl.component_weights()[0], 0.8, 1e-12);
  EXPECT_NEAR(mcl.component_weights()[1], 0.2, 1e-12);
  // Equal shares of the particles, each within its own hypothesis' window, in order.
  for (int i = 0; i < mcl.size(); ++i) {
    const PoseHypothesis& own = h[i < 1000 ? 0 : 1];
    EXPECT_LE(std::hypot(mcl.x()[i] - own.x, mcl.y()[i] - own.y), 0.4 + 1e-9) << i;
  }
  // One scan from the west room: each component's new weight is its old weight times the
  // mean likelihood of its particles (forgetting 1: exact Bayes), normalised.
  sim::LaserModel laser = ScanPlaneLaser(9);
  const LaserScan scan = laser.Scan(world_, {3.0, 2.5, 0.2}, 0.0);
  std::vector<double> mean_like(2, 0.0);
  for (int i = 0; i < mcl.size(); ++i)
    mean_like[i < 1000 ? 0 : 1] += std::exp(mcl.ScanLogLikelihood(scan, mcl.x()[i], mcl.y()[i], mcl.theta()[i])) / 1000;
  ASSERT_TRUE(mcl.Update(scan));
  ASSERT_EQ(mcl.components(), 2);
  const double west = 0.2 * mean_like[1] / (0.2 * mean_like[1] + 0.8 * mean_like[0]);
  EXPECT_NEAR(mcl.component_weights()[1], west, 1e-9 * west + 1e-12);
  double in_west = 0;
  for (int i = 1000; i < mcl.size(); ++i) in_west += mcl.weights()[i];
  EXPECT_NEAR(in_west, mcl.component_weights()[1], 1e-9);
  // Resampling stays within a component: each keeps its 1000 particles and its window.
  mcl.ResampleTo(mcl.size());
  for (int i = 0; i < mcl.size(); ++i) EXPECT_EQ(mcl.x()[i] > 6.0, i < 1000) << i;
}

TEST_F(MixtureTest, TheRightRoomWinsFromASmallPriorOnlyWithMixtureTracking) {
  // The look-alike east room gets 95 % of the prior and 500 particles are shared. Seeded
  // by weight in one cloud, the right room holds 25 particles, and the first scans --
  // before any of them has found the pose -- often resample them away. As a mixture each
  // room keeps its own 250 until the cabinet decides.
  const std::vector<PoseHypothesis> h = {{9.0, 2.5, 0.2, 0.95}, {3.0, 2.5, 0.2, 0.05}};
  int right[2] = {0, 0};  // plain, mixture
  for (int mixture = 0; mixture < 2; ++mixture) {
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      LaserMclOptions o = Options(mixture == 1);
      o.particles = 500;
      o.seed = seed;
      LaserMcl mcl(grid_, o);
      mcl.InitializeAround(h, 1.0, 0.3);
      Turn(&mcl, 60, seed);
      const PoseEstimate e = mcl.Estimate();
      right[mixture] += std::hypot(e.x - 3.0, e.y - 2.5) < 0.2;
      if (mixture == 1) EXPECT_EQ(mcl.components(), 1) << seed;  // the east room pruned
      EXPECT_EQ(mcl.size(), 500);
    }
  }
  std::printf("right room: plain filter %d/10, mixture %d/10\n", right[0], right[1]);
  EXPECT_EQ(right[1], 10);
  EXPECT_LE(right[0], 8);
}

TEST_F(MixtureTest, ComponentsThatMeetMergeAndForgettingDampsTheWeights) {
  // Two hypotheses 0.1 m apart: once compact they are one component of weight 1.
  LaserMcl mcl(grid_, Options(true));
  mcl.InitializeAround({PoseHypothesis{3.0, 2.5, 0.2, 0.5}, PoseHypothesis{3.1, 2.5, 0.2, 0.5}}, 0.1, 0.05);
  ASSERT_EQ(mcl.components(), 2);
  Turn(&mcl, 1, 3);
  EXPECT_EQ(mcl.components(), 1);
  EXPECT_NEAR(mcl.component_weights()[0], 1.0, 1e-12);
  EXPECT_EQ(mcl.size(), 2000);
  // Forgetting 0.5: the new weight is old^0.5 times the scan's mean likelihood.
  LaserMclOptions o = Options(true);
  o.mixture.forgetting = 0.5;
  LaserMcl damped(grid_, o);
  damped.InitializeAround({PoseHypothesis{9.0, 2.5, 0.2, 0.9}, PoseHypothesis{3.0, 2.5, 0.2, 0.1}}, 0.3, 0.1);
  sim::LaserModel laser = ScanPlaneLaser(4);
  const LaserScan scan = laser.Scan(world_, {3.0, 2.5, 0.2}, 0.0);
  std::vector<double> mean_like(2, 0.0);
  for (int i = 0; i < damped.size(); ++i)
    mean_like[i < 1000 ? 0 : 1] +=
        std::exp(damped.ScanLogLikelihood(scan, damped.x()[i], damped.y()[i], damped.theta()[i])) / 1000;
  ASSERT_TRUE(damped.Update(scan));
  const double a = std::sqrt(0.9) * mean_like[0], b = std::sqrt(0.1) * mean_like[1];
  EXPECT_NEAR(damped.component_weights()[1], b / (a + b), 1e-9);
}

TEST_F(MixtureTest, ALostFilterKeepsItsOldBeliefAsOneMoreComponent) {
  LaserMcl mcl(grid_, Options(true));
  mcl.InitializeAround(3.0, 2.5, 0.2, 0.3, 0.1);
  EXPECT_EQ(mcl.components(), 1);  // one hypothesis: the plain filter
  mcl.InitializeAround({PoseHypothesis{9.0, 2.5, 0.2, 3.0}, PoseHypothesis{9.0, 1.0, 0.2, 1.0}}, 0.3, 0.1, 0.4);
  ASSERT_EQ(mcl.components(), 3);
  EXPECT_NEAR(mcl.component_weights()[0], 0.6, 1e-12);
  EXPECT_NEAR(mcl.component_weights()[1], 0.3, 1e-12);
  EXPECT_NEAR(mcl.component_weights()[2], 0.1, 1e-12);
  for (int i = 0; i < 1200; ++i) EXPECT_LT(std::hypot(mcl.x()[i] - 3.0, mcl.y()[i] - 2.5), 0.3 + 1e-9) << i;
  for (int i = 1200; i < 1600; ++i) EXPECT_LT(std::hypot(mcl.x()[i] - 9.0, mcl.y()[i] - 2.5), 0.3 + 1e-9) << i;
  EXPECT_EQ(mcl.size(), 2000);
  // Fewer particles: each component keeps its share.
  mcl.ResampleTo(500);
  EXPECT_EQ(mcl.size(), 500);
  int old_belief = 0;
  for (int i = 0; i < mcl.size(); ++i) old_belief += mcl.x()[i] < 6.0;
  EXPECT_EQ(old_belief, 300);
  // One new hypothesis after an alarm: the old belief and the hypothesis, half each.
  mcl.InitializeAround(9.0, 2.5, 0.2, 0.3, 0.1, 0.5);
  ASSERT_EQ(mcl.components(), 2);
  EXPECT_NEAR(mcl.component_weights()[0], 0.5, 1e-12);
  EXPECT_EQ(mcl.size(), 500);
  // Without mixture tracking the same call is one cloud.
  LaserMcl plain(grid_, Options(false));
  plain.InitializeAround({PoseHypothesis{9.0, 2.5, 0.2, 3.0}, PoseHypothesis{9.0, 1.0, 0.2, 1.0}}, 0.3, 0.1);
  EXPECT_EQ(plain.components(), 1);
}

}  // namespace
}  // namespace semloc
