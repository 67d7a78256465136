#include "localization/laser/laser_mcl.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/angles.h"
#include "core/rng.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"
#include "filter_test_util.h"
#include "test_util.h"

namespace semloc {
namespace {

using testing::PlainFilter;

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
  EXPECT_EQ(value(10.01, 6.0), OccupancyGrid::kOccupied);  // x = 10: the cells on both sides of it
  EXPECT_EQ(value(9.99, 6.0), OccupancyGrid::kOccupied);
  EXPECT_EQ(value(9.94, 6.0), OccupancyGrid::kFree);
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

TEST(BeamModel, RayCastAndMixtureByHand) {
  // A 10 x 10 grid of 1 m cells, its origin at (-2, -2): a wall (occupied) at grid
  // column 7, unknown at column 5 (it does not stop a ray), the rest free.
  OccupancyGrid g;
  g.resolution_m = 1.0;
  g.origin_x = g.origin_y = -2;
  g.width = g.height = 10;
  g.cells.assign(100, OccupancyGrid::kFree);
  for (int cy = 0; cy < 10; ++cy) g.cells[cy * 10 + 7] = OccupancyGrid::kOccupied, g.cells[cy * 10 + 5] = OccupancyGrid::kUnknown;
  BeamModelOptions o;
  o.z_hit = 0.8, o.z_short = 0.1, o.z_rand = 0.1, o.sigma_hit_m = 0.5, o.lambda_short = 0.2, o.range_max_m = 20;
  const BeamModel model(g, o);
  // From (0.5, 0.5) (grid 2.5, 2.5) along +x the wall's face is at grid x = 7: 4.5 m.
  EXPECT_NEAR(model.RayCast(0.5, 0.5, 0), 4.5, 1e-9);
  // At 45 degrees: the face x = 7 is reached at y = 2.5 + 4.5 = 7, range 4.5 sqrt(2).
  EXPECT_NEAR(model.RayCast(0.5, 0.5, kPi / 4), 4.5 * std::sqrt(2.0), 1e-9);
  // Backwards (-x) nothing is hit before the grid ends: range_max.
  EXPECT_NEAR(model.RayCast(0.5, 0.5, kPi), 20, 1e-9);
  // The mixture for one beam: at r = r* = 4.5 (no short term), and at r = 2 < r*.
  auto log_p = [&](float r) {
    const float ex = r, ey = 0;
    return model.LogLikelihood(0.5, 0.5, 0, &ex, &ey, 1, 0, 0);
  };
  const double norm = 0.8 / (std::sqrt(2 * kPi) * 0.5), rand = 0.1 / 20;
  EXPECT_NEAR(log_p(4.5f), std::log(norm + rand), 1e-6);
  EXPECT_NEAR(log_p(2.0f), std::log(norm * std::exp(-2.5 * 2.5 / (2 * 0.25)) + 0.1 * 0.2 * std::exp(-0.2 * 2) + rand), 1e-6);
  // Past the wall (r > r*): no short term.
  EXPECT_NEAR(log_p(5.0f), std::log(norm * std::exp(-0.25 / 0.5) + rand), 1e-6);
}

TEST_F(LaserMclTest, TheBeamModelAlsoPrefersTheTruePose) {
  // The same scan scored by both sensor models: each is best at the truth.
  const sim::CollisionWorld world(room_.world);
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  sim::LaserModel laser(spec, 3);
  const Eigen::Vector3d pose(6.0, 5.0, 0.7);
  const LaserScan scan = laser.Scan(world, pose, 0.0);
  for (const LaserSensorModel m : {LaserSensorModel::kLikelihoodField, LaserSensorModel::kBeam}) {
    LaserMclOptions o;
    o.model = m;
    const LaserMcl mcl(grid_, PlainFilter(10), o);
    const double at_truth = mcl.ScanLogLikelihood(scan, pose.x(), pose.y(), pose.z());
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0, -0.3, 0), Eigen::Vector3d(0, 0, 0.1)})
      EXPECT_GT(at_truth, mcl.ScanLogLikelihood(scan, pose.x() + d.x(), pose.y() + d.y(), pose.z() + d.z()) + 1);
  }
}

TEST(LaserMount, EndpointsAreInTheRobotFrameThroughTheMounting) {
  // A laser 0.4 m ahead and 0.1 m left of the robot's origin, turned 90 degrees left:
  // its beam at angle 0 with range 2 ends at (0.4, 2.1) in the robot frame; its beam at
  // -90 degrees with range 1 at (1.4, 0.1).
  LaserScan scan;
  scan.angle_min = -kPi / 2, scan.angle_increment = kPi / 2, scan.range_max = 10;
  scan.ranges = {1.0f, 2.0f};
  scan.mount_x = 0.4, scan.mount_y = 0.1, scan.mount_yaw = kPi / 2;
  const LaserMcl::ScanBeams b = LaserMcl::Beams(scan, 10, 10);
  ASSERT_EQ(b.ex.size(), 2u);
  EXPECT_NEAR(b.ex[0], 1.4, 1e-6);
  EXPECT_NEAR(b.ey[0], 0.1, 1e-6);
  EXPECT_NEAR(b.ex[1], 0.4, 1e-6);
  EXPECT_NEAR(b.ey[1], 2.1, 1e-6);
  EXPECT_EQ(b.ox, 0.4);
  EXPECT_EQ(b.oy, 0.1);
  // The beam model casts from the laser: a wall 3 m ahead of a robot at the origin of a
  // grid of 0.5 m cells is 2.6 m ahead of a laser mounted 0.4 m forward.
  OccupancyGrid g;
  g.resolution_m = 0.5;
  g.origin_x = g.origin_y = -5;
  g.width = g.height = 20;
  g.cells.assign(400, OccupancyGrid::kFree);
  for (int cy = 0; cy < 20; ++cy) g.cells[cy * 20 + 16] = OccupancyGrid::kOccupied;  // x in [3, 3.5)
  BeamModelOptions o;
  const BeamModel model(g, o);
  const float ex = 3.0f, ey = 0.1f;  // the endpoint of a 2.6 m beam, in the robot frame
  const double log_norm = std::log(o.z_hit / (std::sqrt(2 * kPi) * o.sigma_hit_m) + o.z_rand / o.range_max_m);
  EXPECT_NEAR(model.LogLikelihood(0, 0, 0, &ex, &ey, 1, 0.4, 0.1), log_norm, 1e-6);
}

TEST_F(LaserMclTest, AMountedLasersScanPeaksAtTheRobotsPose) {
  // The simulated laser scans from its mounting on the robot; scored with the mounting,
  // the robot's pose fits best; scored as if the laser sat at the robot's origin, the
  // pose that fits is off by the mounting.
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(4);
  const Eigen::Vector3d robot(6.0, 5.0, 0.7);
  const double mx = 0.3, my = -0.2, myaw = kPi;  // a rear-facing laser
  const Eigen::Vector3d at(robot.x() + std::cos(robot.z()) * mx - std::sin(robot.z()) * my,
                           robot.y() + std::sin(robot.z()) * mx + std::cos(robot.z()) * my, robot.z() + myaw);
  LaserScan scan = laser.Scan(world, at, 0.0);
  scan.mount_x = mx, scan.mount_y = my, scan.mount_yaw = myaw;
  for (const LaserSensorModel m : {LaserSensorModel::kLikelihoodField, LaserSensorModel::kBeam}) {
    LaserMclOptions o;
    o.model = m;
    const LaserMcl mcl(grid_, PlainFilter(10), o);
    const double at_robot = mcl.ScanLogLikelihood(scan, robot.x(), robot.y(), robot.z());
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0, -0.3, 0), Eigen::Vector3d(0, 0, 0.1)})
      EXPECT_GT(at_robot, mcl.ScanLogLikelihood(scan, robot.x() + d.x(), robot.y() + d.y(), robot.z() + d.z()) + 1);
    LaserScan unmounted = scan;
    unmounted.mount_x = unmounted.mount_y = unmounted.mount_yaw = 0;
    EXPECT_GT(mcl.ScanLogLikelihood(unmounted, at.x(), at.y(), at.z()), at_robot - 1e-3);
    EXPECT_GT(at_robot, mcl.ScanLogLikelihood(unmounted, robot.x(), robot.y(), robot.z()) + 1);
  }
}

TEST_F(LaserMclTest, BeamSkippingLeavesOutTheBeamsTheMapDoesNotHave) {
  // A localized cloud around a pose in the room and a scan whose middle 12 beams hit a
  // person 1 m ahead, far from every wall for every particle: with beam skipping those 12
  // are left out besides whatever the clean scan leaves out (beams past the table's
  // edge), so the weights are those of the scan without the 12; with too many such
  // beams, or a cloud that is not localized, every beam counts.
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(5);
  const Eigen::Vector3d pose(6.0, 5.0, 0.0);
  LaserScan clean = laser.Scan(world, pose, 0.0);
  const int beams = static_cast<int>(clean.ranges.size());
  LaserScan person = clean, without = clean;
  const int middle = beams / 2;
  for (int k = middle - 6; k < middle + 6; ++k) person.ranges[k] = 1.0f, without.ranges[k] = clean.range_max;
  auto weights = [&](const LaserScan& scan, bool skip, double spread_m) {
    LaserMclOptions o;
    o.max_beams = beams;  // every valid beam, so that the two scans' beams line up
    o.beam_skip = skip;
    LaserMcl mcl(grid_, PlainFilter(500), o);
    mcl.InitializeAround(pose.x(), pose.y(), pose.z(), spread_m, 0.05);
    EXPECT_TRUE(mcl.Update(scan));
    return std::make_pair(mcl.weights(), mcl.skipped_beams());
  };
  const auto [skipped, count] = weights(person, true, 0.1);
  const auto [reference, clean_count] = weights(without, true, 0.1);
  EXPECT_EQ(weights(clean, true, 0.1).second, clean_count);
  EXPECT_LE(clean_count, 4);
  EXPECT_EQ(count, clean_count + 12);
  ASSERT_EQ(skipped.size(), reference.size());
  for (size_t i = 0; i < skipped.size(); ++i) EXPECT_NEAR(skipped[i], reference[i], 1e-9 + 1e-6 * reference[i]) << i;
  // Without skipping the person's beams count, and the weights differ.
  const auto [plain, none] = weights(person, false, 0.1);
  EXPECT_EQ(none, 0);
  double diff = 0;
  for (size_t i = 0; i < plain.size(); ++i) diff += std::abs(plain[i] - reference[i]);
  EXPECT_GT(diff, 1e-3);  // so the match above is no tautology
  // A cloud spread over 4 m is not localized: nothing is skipped.
  EXPECT_EQ(weights(person, true, 4.0).second, 0);
  // Nearly every beam on a person (more than 90 %): the cloud may be wrong, all count.
  LaserScan crowd = clean;
  for (int k = 0; k < beams * 95 / 100; ++k) crowd.ranges[k] = 1.0f;
  EXPECT_EQ(weights(crowd, true, 0.1).second, 0);
}

TEST(LikelihoodField, UnknownSpaceIsNeitherAHitNorAMiss) {
  // A 10 x 1 grid of 1 m cells: occupied at x = 0, free at 1-4, unknown at 5-9. One
  // endpoint at a cell centre, the robot at the origin.
  OccupancyGrid g;
  g.resolution_m = 1.0;
  g.width = 10, g.height = 1;
  g.cells.assign(10, OccupancyGrid::kUnknown);
  g.cells[0] = OccupancyGrid::kOccupied;
  for (int i = 1; i < 5; ++i) g.cells[i] = OccupancyGrid::kFree;
  LikelihoodFieldOptions o;
  o.sigma_hit_m = 2.0, o.z_hit = 0.9, o.z_rand = 0.1, o.range_max_m = 20;
  auto log_p = [](const LikelihoodField& f, float x) {
    const float y = 0.5f;
    return f.LogLikelihood(0, 0, 0, &x, &y, 1);
  };
  // p = z_hit N(d; 0, sigma) + z_rand / range_max, d to the occupied cell's centre.
  auto hit = [&](double d) {
    return std::log(0.9 * std::exp(-d * d / 8) / (std::sqrt(2 * kPi) * 2.0) + 0.1 / 20);
  };
  const LikelihoodField plain(g, o);
  EXPECT_NEAR(log_p(plain, 3.5f), hit(3.0), 1e-6);  // free
  EXPECT_NEAR(log_p(plain, 6.5f), hit(6.0), 1e-6);  // unknown, scored as free
  o.unknown_space = true;
  const LikelihoodField unknown(g, o);
  EXPECT_NEAR(log_p(unknown, 3.5f), hit(3.0), 1e-6);        // free: unchanged
  EXPECT_NEAR(log_p(unknown, 6.5f), std::log(1.0 / 20), 1e-6);  // unknown: 1 / range_max
  EXPECT_NEAR(log_p(unknown, 12.5f), std::log(0.1 / 20), 1e-6);  // off the grid: z_rand / range_max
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

// The batch (eight particles a lane each on an AVX2 machine) gives LogLikelihood's bits
// for every particle: poses on the grid, off it, straddling its edge, NaN, and a count
// that is not a multiple of eight, from any begin.
TEST_F(LaserMclTest, BatchedLikelihoodsAreTheScalarOnesBitForBit) {
  OccupancyGrid turned = grid_;  // a map whose frame is turned and moved
  turned.origin_yaw = 0.3, turned.origin_x = -1.7, turned.origin_y = 0.45;
  for (const OccupancyGrid* g : {&grid_, &turned}) {
    const LikelihoodField field(*g, {});
    Rng rng(3);
    std::vector<float> ex, ey;
    for (int k = 0; k < 61; ++k) {
      ex.push_back(static_cast<float>(rng.Uniform(-12, 12)));
      ey.push_back(static_cast<float>(rng.Uniform(-12, 12)));
    }
    std::vector<double> x, y, theta;
    for (int i = 0; i < 1003; ++i) {
      x.push_back(rng.Uniform(-3, 13));
      y.push_back(rng.Uniform(-3, 11));
      theta.push_back(rng.Uniform(-10, 10));
    }
    x[5] = std::nan(""), y[17] = std::nan(""), theta[40] = std::nan(""), x[41] = 1e30;
    // On the unturned map also with the cloud's cached cos and sin of the headings.
    HeadingTrig trig;
    trig.TakeAll(theta, 1);
    EXPECT_EQ(field.HeadingsUnrotated(), g == &grid_);
    const HeadingTrig* const paths[] = {nullptr, &trig};
    for (const HeadingTrig* cached : paths) {
      if (cached && !field.HeadingsUnrotated()) continue;
      for (const int begin : {0, 3}) {
        std::vector<double> out(x.size(), -1);
        field.LogLikelihoods(x.data(), y.data(), theta.data(), begin, static_cast<int>(x.size()), ex.data(),
                             ey.data(), 61, out.data(), cached);
        for (size_t i = 0; i < x.size(); ++i) {
          const double expected =
              static_cast<int>(i) < begin ? -1.0 : field.LogLikelihood(x[i], y[i], theta[i], ex.data(), ey.data(), 61);
          ASSERT_EQ(std::memcmp(&out[i], &expected, sizeof(double)), 0)
              << i << ": " << out[i] << " vs " << expected << (cached ? " (cached headings)" : "");
        }
      }
    }
  }
}

TEST_F(LaserMclTest, TheRasterisedMapStandsWhereTheWorldIs) {
  // Noise-free scans from 40 poses, each fitted by a pattern search in a sharp field
  // (every beam): on average the best fit is the true pose. Walls on cell boundaries
  // drawn into one side only put it 2.5 cm off in x and y.
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(1);
  LaserMclOptions o;
  o.field.sigma_hit_m = 0.05;
  o.max_beams = 1000;
  const LaserMcl mcl(grid_, PlainFilter(2000), o);
  Rng rng(3, "raster");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  while (n < 40) {
    const Eigen::Vector3d truth(rng.Uniform(0.6, 9.4), rng.Uniform(0.6, 7.4), rng.Uniform(-kPi, kPi));
    int cx, cy;
    if (!grid_.CellOf(truth.x(), truth.y(), &cx, &cy) || mcl.field().DistanceM(cx, cy) < 0.5) continue;
    LaserScan scan = laser.Scan(world, truth, 0.0);
    scan.ranges = laser.TrueRanges(world, truth);
    const LaserMcl::ScanBeams beams = mcl.Beams(scan);
    Eigen::Vector3d fit = truth, step(0.04, 0.04, 0.01);
    double best = mcl.LogLikelihood(beams, fit.x(), fit.y(), fit.z());
    while (step.x() > 0.002) {
      bool moved = false;
      for (int d = 0; d < 3; ++d) {
        for (double sign : {-1.0, 1.0}) {
          Eigen::Vector3d trial = fit;
          trial[d] += sign * step[d];
          const double ll = mcl.LogLikelihood(beams, trial.x(), trial.y(), trial.z());
          if (ll > best) best = ll, fit = trial, moved = true;
        }
      }
      if (!moved) step /= 2;
    }
    mean += (fit - truth) / 40;
    ++n;
  }
  EXPECT_LT(std::abs(mean.x()), 0.005);
  EXPECT_LT(std::abs(mean.y()), 0.005);
  EXPECT_LT(std::abs(mean.z()), 0.002);
}

TEST_F(LaserMclTest, GlobalInitialisationConvergesInAnAsymmetricRoom) {
  const sim::CollisionWorld world(room_.world);
  sim::LaserModel laser = ScanPlaneLaser(3);
  FilterOptions options = PlainFilter(5000);
  LaserMcl mcl(grid_, options, {});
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
  FilterOptions options = PlainFilter(4000);
  LaserMcl mcl(grid_, options, {});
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
  FilterOptions options = PlainFilter(20000);
  LaserMcl mcl(grid_, options, {});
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
  FilterOptions options = PlainFilter(4000);
  LaserMcl mcl(grid_, options, {});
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
  LaserMcl a(grid_, options, {}), b(grid_, options, {});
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
  FilterOptions options = PlainFilter(300);
  LaserMcl mcl(grid_, options, {});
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

TEST_F(LaserMclTest, MoveHeaviestModeMovesThatModesParticlesAndKeepsTheWeights) {
  FilterOptions options = PlainFilter(2000);
  LaserMcl mcl(grid_, options, {});
  mcl.InitializeAround({PoseHypothesis{3.0, 6.0, 0.5, 0.6}, PoseHypothesis{8.0, 2.0, -1.0, 0.4}}, 0.2, 0.05);
  const std::vector<double> before_x = mcl.x(), before_w = mcl.weights();
  const int moved = mcl.MoveHeaviestMode({6.0, 4.0, 2.0, 1}, 0.1, 0.02);
  int near_first = 0;
  for (int i = 0; i < mcl.size(); ++i) {
    EXPECT_EQ(mcl.weights()[i], before_w[i]);
    if (before_x[i] < 5) {  // of the first mode: now around (6, 4, 2)
      ++near_first;
      EXPECT_LE(std::hypot(mcl.x()[i] - 6.0, mcl.y()[i] - 4.0), 0.1 + 1e-9);
      EXPECT_LE(std::abs(AngleDiff(mcl.theta()[i], 2.0)), 0.02 + 1e-9);
    } else {
      EXPECT_EQ(mcl.x()[i], before_x[i]);
    }
  }
  EXPECT_EQ(moved, near_first);
  EXPECT_NEAR(moved, 1200, 100);
  EXPECT_NEAR(mcl.Estimate().x, 6.0, 0.05);
}

TEST_F(LaserMclTest, EstimateNearStaysWithTheReportedModeUntilAnotherIsClearlyHeavier) {
  // Two clouds, 60 % and 40 % of the weight. Estimate() reports the heavier; with a
  // switch ratio of 2, a caller that reported the lighter one keeps it (0.6 < 2 x 0.4),
  // with 1.2 it moves (0.6 > 1.2 x 0.4).
  FilterOptions options = PlainFilter(5000);
  LaserMcl mcl(grid_, options, {});
  mcl.InitializeAround({PoseHypothesis{3.0, 6.0, 0.5, 0.6}, PoseHypothesis{8.0, 2.0, -1.0, 0.4}}, 0.2, 0.05);
  const PoseEstimate heavy = mcl.Estimate();
  EXPECT_NEAR(heavy.x, 3.0, 0.05);
  EXPECT_NEAR(heavy.y, 6.0, 0.05);
  PoseEstimate reported;
  reported.x = 8.1, reported.y = 2.1;  // near the lighter cloud
  EXPECT_EQ(mcl.EstimateNear(reported).x, heavy.x);  // ratio 1 (default): always the heaviest
  options.mode_switch_ratio = 2.0;
  LaserMcl sticky(grid_, options, {});
  sticky.InitializeAround({PoseHypothesis{3.0, 6.0, 0.5, 0.6}, PoseHypothesis{8.0, 2.0, -1.0, 0.4}}, 0.2, 0.05);
  const PoseEstimate kept = sticky.EstimateNear(reported);
  EXPECT_NEAR(kept.x, 8.0, 0.05);
  EXPECT_NEAR(kept.y, 2.0, 0.05);
  EXPECT_NEAR(kept.theta, -1.0, 0.02);
  EXPECT_NEAR(sticky.EstimateNear(heavy).x, heavy.x, 1e-12);  // reported the heavier: stays
  options.mode_switch_ratio = 1.2;
  LaserMcl loose(grid_, options, {});
  loose.InitializeAround({PoseHypothesis{3.0, 6.0, 0.5, 0.6}, PoseHypothesis{8.0, 2.0, -1.0, 0.4}}, 0.2, 0.05);
  EXPECT_NEAR(loose.EstimateNear(reported).x, 3.0, 0.05);
}

}  // namespace
}  // namespace semloc
