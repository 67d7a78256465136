// Semantics and laser in one filter (PipelineOptions::method kFused): a room that each
// sensor alone cannot resolve -- its walls are point-symmetric, so a scan fits the true
// pose and its half-turn about the centre equally; two bearings leave a one-dimensional
// family of poses -- is resolved by one cloud weighed by both.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "core/angles.h"
#include "core/occupancy_grid.h"
#include "localization/laser/laser_mcl.h"
#include "localization/mcl/semantic_mcl.h"
#include "localization/localizer.h"

namespace semloc {
namespace {

constexpr double kTx = 3.0, kTy = 2.0, kTheta = 0.4;  // the robot's pose
constexpr double kLaserHeight = 0.3;

// 12 x 6 m, symmetric under the half-turn about (6, 3). The two objects hang above the
// scan plane (z = 2 m): the laser does not see them, and the walls keep the symmetry.
FloorPlan SymmetricRoom() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {12, 0}, {12, 6}, {0, 6}, {0, 0}}, 3.0});
  for (const auto& [name, x, y] : {std::tuple<const char*, double, double>{"door", 0.0, 1.5}, {"window", 12.0, 4.2}}) {
    MapObject o;
    o.class_name = name;
    o.x = x, o.y = y, o.z = 2.0;
    o.size = Eigen::Vector3d(0.5, 0.05, 0.5);
    p.objects.push_back(o);
  }
  return p;
}

std::vector<BearingObservation> Bearings(const FloorPlan& map) {
  std::vector<BearingObservation> z;
  for (const MapObject& o : map.objects) z.push_back({o.class_name, AngleDiff(std::atan2(o.y - kTy, o.x - kTx), kTheta)});
  return z;
}

// 360 beams ray-cast from the pose on the rasterised plan: an exact scan.
LaserScan Scan(const OccupancyGrid& grid) {
  const BeamModel caster(grid, BeamModelOptions{});
  LaserScan s;
  s.angle_min = -kPi, s.angle_increment = kTwoPi / 360, s.range_min = 0.05, s.range_max = 30;
  for (int k = 0; k < 360; ++k)
    s.ranges.push_back(static_cast<float>(caster.RayCast(kTx, kTy, kTheta + s.angle_min + k * s.angle_increment)));
  return s;
}

FilterOptions Filter() {
  FilterOptions f;
  f.particles = 5000;
  f.initial_particles = 300000;  // a uniform prior dense enough for both sharp likelihoods
  f.seed = 4;
  return f;
}

double PositionError(const PoseEstimate& e) { return std::hypot(e.x - kTx, e.y - kTy); }

TEST(Fused, OneCloudWeighedByBearingsAndScansResolvesWhatNeitherSensorCanAlone) {
  const FloorPlan map = SymmetricRoom();
  const OccupancyGrid grid = RasterizeFloorPlan(map, 0.05, kLaserHeight);
  const LaserScan scan = Scan(grid);
  const std::vector<BearingObservation> z = Bearings(map);
  constexpr int kUpdates = 5;  // the robot stands still

  // The laser alone: the true pose and its half-turn about the centre, each about half
  // the weight.
  LaserMcl laser(grid, Filter(), LaserMclOptions{});
  laser.InitializeUniform();
  for (int k = 0; k < kUpdates; ++k) {
    ASSERT_TRUE(laser.Update(scan));
    laser.ResampleIfNeeded();
  }
  const std::vector<PoseHypothesis> modes = laser.Modes(0.2);
  ASSERT_GE(modes.size(), 2u);
  bool truth = false, mirror = false;
  for (const PoseHypothesis& m : modes) {
    truth |= std::hypot(m.x - kTx, m.y - kTy) < 0.2 && std::abs(AngleDiff(m.theta, kTheta)) < 0.05;
    mirror |= std::hypot(m.x - (12 - kTx), m.y - (6 - kTy)) < 0.2 && std::abs(AngleDiff(m.theta, kTheta + kPi)) < 0.05;
  }
  EXPECT_TRUE(truth && mirror) << modes.size() << " modes";
  EXPECT_LT(laser.Estimate().mode_mass, 0.8);

  // The bearings alone: poses along a curve through both objects fit; no single place.
  SemanticMcl bearings(map, Filter(), SemanticMclOptions{});
  bearings.InitializeUniform();
  for (int k = 0; k < kUpdates; ++k) {
    ASSERT_TRUE(bearings.Update(z));
    bearings.ResampleIfNeeded();
  }
  EXPECT_FALSE(bearings.Estimate().localized);

  // Both on one cloud, each feeding its own augmented-MCL channel: one place, the true one.
  SemanticMcl fused(map, Filter(), SemanticMclOptions{});
  LaserModel model(grid, LaserMclOptions{});
  fused.InitializeUniform();
  for (int k = 0; k < kUpdates; ++k) {
    ASSERT_TRUE(fused.Update(z));
    ASSERT_TRUE(model.Weigh(scan, fused.cloud(), 1));
    fused.ResampleIfNeeded();
  }
  const PoseEstimate e = fused.Estimate();
  EXPECT_TRUE(e.localized);
  EXPECT_GT(e.mode_mass, 0.95);
  EXPECT_LT(PositionError(e), 0.1);
  EXPECT_LT(std::abs(AngleDiff(e.theta, kTheta)), 0.03);
}

TEST(Fused, LaserModelWeighsAnyCloudAsLaserMclWeighsItsOwn) {
  // The same states and scan: LaserMcl::Update and LaserModel::Weigh on a copy of its
  // cloud give the same weights bit for bit.
  const FloorPlan map = SymmetricRoom();
  const OccupancyGrid grid = RasterizeFloorPlan(map, 0.05, kLaserHeight);
  const LaserScan scan = Scan(grid);
  FilterOptions f = Filter();
  f.initial_particles = 0;
  LaserMcl mcl(grid, f, LaserMclOptions{});
  mcl.InitializeUniform();
  ParticleCloud cloud(f, false, "copy");
  cloud.x = mcl.x(), cloud.y = mcl.y(), cloud.theta = mcl.theta(), cloud.w = mcl.weights();
  LaserModel model(grid, LaserMclOptions{});
  ASSERT_TRUE(mcl.Update(scan));
  ASSERT_TRUE(model.Weigh(scan, &cloud));
  EXPECT_EQ(cloud.w, mcl.weights());
  EXPECT_EQ(model.mean_beam_likelihood(), mcl.mean_beam_likelihood());
  LaserScan empty = scan;
  std::fill(empty.ranges.begin(), empty.ranges.end(), NAN);
  EXPECT_FALSE(model.Weigh(empty, &cloud));
}

TEST(Fused, PipelineReadsBothSensorsAndChecksBothModels) {
  PipelineOptions o;
  o.method = "fused";
  const SensorStreams s = TraitsOf(o, /*odometry_available=*/true).consumed;
  EXPECT_TRUE(s.detections && s.laser && s.features && s.odometry);
  EXPECT_FALSE(s.imu);
  EXPECT_TRUE(TraitsOf(o, false).consumed.imu);  // no odometry: the IMU drives the motion model
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.laser.max_beams = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("laser.max_beams"), std::string::npos) << error;
  o.laser.max_beams = 60;
  o.semantic.bearing_sigma_rad = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("bearing_sigma"), std::string::npos) << error;
  o.semantic.bearing_sigma_rad = 0.05;
  o.laser_verifier.enabled = true;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("laser_verifier"), std::string::npos) << error;
  EXPECT_EQ(TraitsOf(o, true).bound_model, "");  // no bound of both sensors together

  // Frames with a scan weigh it; the estimate stays finite through frames without one.
  o.laser_verifier.enabled = false;
  o.filter.particles = 2000;
  const FloorPlan map = SymmetricRoom();
  const std::unique_ptr<Localizer> pipeline = MakeLocalizer(map, o);
  const LaserScan scan = Scan(RasterizeFloorPlan(map, 0.05, kLaserHeight));
  for (int k = 0; k < 20; ++k) {
    SensorFrame frame;
    frame.index = k, frame.t = k * 0.1;
    if (k % 2 == 0) frame.scan = scan;
    const FrameEstimate e = pipeline->Process(frame);
    EXPECT_EQ(e.scan_weighed, k % 2 == 0) << k;
    EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y));
  }
  EXPECT_EQ(pipeline->times().Stats("laser_update").count, 10u);
}

}  // namespace
}  // namespace semloc
