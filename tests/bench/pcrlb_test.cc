// The posterior Cramér-Rao lower bound (bench/harness/pcrlb.h): a Kalman filter meets it
// on a linear-Gaussian problem, a bearing's gradient is the geometry's, and the bound of
// a semantic run falls with more objects and rises with more noise.
#include "bench/harness/pcrlb.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <map>
#include <string>

#include "core/angles.h"
#include "core/rng.h"
#include "sim/motion/trajectory.h"
#include "sim/sensors/camera_model.h"
#include "sim/simulator.h"
#include "sim/world/collision_world.h"
#include "test_util.h"

namespace semloc::harness {
namespace {

// Constant velocity in 1D, position measured: the Kalman filter is the optimal
// estimator and its covariance the bound, so over many runs its mean squared error
// equals the bound's (and PcrlbRecursion's covariance, computed separately, is the same
// as the filter's own).
TEST(Pcrlb, AKalmanFilterMeetsTheBoundOnALinearGaussianProblem) {
  const double dt = 0.1, q = 0.5, r = 0.04;
  Eigen::Matrix2d F, Q, P0;
  F << 1, dt, 0, 1;
  Q << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  P0 << 4, 0, 0, 1;
  const Eigen::RowVector2d H(1, 0);
  constexpr int kSteps = 30, kRuns = 4000;
  PcrlbRecursion bound(P0);
  for (int k = 0; k < kSteps; ++k) {
    bound.Predict(F, Q);
    bound.Update(H.transpose() * H / r);
  }
  Rng rng(11, "pcrlb_test");
  const Eigen::LLT<Eigen::Matrix2d> q_chol(Q), p0_chol(P0);
  double sq_position = 0, sq_velocity = 0;
  for (int run = 0; run < kRuns; ++run) {
    Eigen::Vector2d x = p0_chol.matrixL() * Eigen::Vector2d(rng.Normal(1), rng.Normal(1));
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    Eigen::Matrix2d P = P0;
    for (int k = 0; k < kSteps; ++k) {
      x = F * x + q_chol.matrixL() * Eigen::Vector2d(rng.Normal(1), rng.Normal(1));
      const double z = x[0] + rng.Normal(std::sqrt(r));
      m = F * m;
      P = F * P * F.transpose() + Q;
      const Eigen::Vector2d K = P * H.transpose() / (H * P * H.transpose() + r);
      m += K * (z - H * m);
      P = (Eigen::Matrix2d::Identity() - K * H) * P;
    }
    sq_position += (m - x)[0] * (m - x)[0];
    sq_velocity += (m - x)[1] * (m - x)[1];
  }
  // 4000 runs: the mean of squares is within 2.2% (one sigma) of its expectation.
  EXPECT_NEAR(sq_position / kRuns / bound.covariance()(0, 0), 1.0, 0.08);
  EXPECT_NEAR(sq_velocity / kRuns / bound.covariance()(1, 1), 1.0, 0.08);
}

TEST(Pcrlb, PredictLeadingIsPredictWithTheRestStill) {
  Eigen::MatrixXd P(4, 4);
  P << 4, 1, 0.5, 0.2, 1, 3, 0.1, 0.3, 0.5, 0.1, 2, 0.4, 0.2, 0.3, 0.4, 1;
  Eigen::MatrixXd Fa(2, 2), Qa(2, 2);
  Fa << 1, 0.1, 0.2, 0.9;
  Qa << 0.01, 0.002, 0.002, 0.02;
  PcrlbRecursion a(P), b(P);
  a.PredictLeading(Fa, Qa);
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(4, 4), Q = Eigen::MatrixXd::Zero(4, 4);
  F.topLeftCorner(2, 2) = Fa;
  Q.topLeftCorner(2, 2) = Qa;
  b.Predict(F, Q);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-12);
}

// A small object far away: its box centre's azimuth is the centre's, whose gradient in
// (x, y, theta) is (dy / r^2, -dx / r^2, -1).
TEST(Pcrlb, BearingGradientIsTheGeometrys) {
  const MapObject o{"chair", 6, 4, 0, 0.3, {0.02, 0.02, 2.0}};
  const EquirectCamera camera{1920, 960};
  const Eigen::Vector3d pose(1, 1, 0.4);
  const auto g = BearingGradient(o, camera, pose, 1.2);
  ASSERT_TRUE(g.has_value());
  const double dx = 5, dy = 3, r2 = dx * dx + dy * dy;
  EXPECT_NEAR(g->x(), dy / r2, 2e-4);
  EXPECT_NEAR(g->y(), -dx / r2, 2e-4);
  EXPECT_NEAR(g->z(), -1, 1e-6);
}

TEST(Pcrlb, BearingInformationIsTheSimulatedDetectorsByMonteCarlo) {
  // Brute force: the detector's boxes drawn 20 000 times at one pose (its white jitter
  // and its misses; drift, false positives and confusion off), and the Fisher
  // information estimated as the mean outer product of the score, d/dpose of the
  // detected bearings' Gaussian log-density, each bearing's model differentiated here
  // by its own central differences of the projection. It is the bound's.
  sim::Scenario room = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  sim::CameraSpec& cam = room.sensors.camera;
  cam.center_gm_px = 0, cam.size_gm_frac = 0, cam.false_positives_per_frame = 0, cam.confusion_rate = 0;
  const sim::MotionState m = sim::Trajectory(room.trajectory, room.duration_s, room.seed).At(2.0);
  const Eigen::Matrix3d bound = BearingPoseInformation(room, m);

  const FloorPlan plan = sim::SensedWorld(room);
  const sim::CollisionWorld world(plan);
  const std::vector<sim::TrueBox> boxes = sim::VisibleBoxes(plan, world, cam, m.position, m.yaw);
  ASSERT_GE(boxes.size(), 3u);
  const EquirectCamera camera{cam.width, cam.height};
  const double sigma = cam.center_white_px * kTwoPi / cam.width;
  std::map<std::string, std::pair<double, Eigen::Vector3d>> model;  // by class: each is unique in the room
  for (const sim::TrueBox& box : boxes) {
    const MapObject& o = plan.objects[box.object];
    auto h = [&](const Eigen::Vector3d& p) {
      return camera.BearingFromU(sim::ProjectBox(o, camera, {p.x(), p.y(), m.position.z()}, p.z())->u);
    };
    const Eigen::Vector3d pose(m.position.x(), m.position.y(), m.yaw);
    Eigen::Vector3d g;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d step = 1e-4 * Eigen::Vector3d::Unit(k);
      g[k] = WrapAngle(h(pose + step) - h(pose - step)) / 2e-4;
    }
    ASSERT_TRUE(model.emplace(o.class_name, std::make_pair(h(pose), g)).second) << o.class_name;
  }
  sim::DetectionNoise detector(cam, plan, room.classes, 99);
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  constexpr int kDraws = 20000;
  for (int k = 0; k < kDraws; ++k) {
    Eigen::Vector3d score = Eigen::Vector3d::Zero();
    for (const Detection& d : detector.Apply(boxes, k * 0.1, m.yaw_rate)) {
      const auto& [h, g] = model.at(d.class_name);
      score += WrapAngle(camera.BearingFromU(d.u) - h) / (sigma * sigma) * g;
    }
    sum += score * score.transpose();
  }
  const Eigen::Matrix3d brute = sum / kDraws;
  // Each entry's Monte-Carlo error is about sqrt(2 / 20000) = 1 % of the diagonal's scale.
  const double scale = bound.diagonal().maxCoeff();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(brute(i, j), bound(i, j), 0.04 * scale) << i << "," << j;
  EXPECT_NEAR(brute.trace() / bound.trace(), 1.0, 0.03);
  EXPECT_NEAR(brute.determinant() / bound.determinant(), 1.0, 0.1);
}

std::vector<double> Times(double rate, double duration) {
  std::vector<double> t;
  for (int k = 0; k / rate <= duration; ++k) t.push_back(k / rate);
  return t;
}

class PcrlbMotionTest : public ::testing::TestWithParam<PcrlbMotion> {};

TEST_P(PcrlbMotionTest, FallsWithMoreObjectsAndRisesWithMoreNoise) {
  const PcrlbMotion motion = GetParam();
  const sim::Scenario room = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  const std::vector<double> t = Times(15, room.duration_s);
  const auto base = SemanticPcrlb(room, t, motion);
  ASSERT_EQ(base.size(), t.size());
  // Below the prior (a 10 x 8 m room: 3.7 m; any heading: 1.8 rad) from the first
  // frame's bearings on, and falling as the walk goes on (measured with the IMU: 0.73 m
  // and 0.11 rad at the first frame, 0.38 m and 0.044 rad after 6 s).
  EXPECT_LT(base.front().position_m, 1.0);
  EXPECT_LT(base.front().orientation_rad, 0.2);
  EXPECT_LT(base.back().position_m, 0.6 * base.front().position_m);
  EXPECT_LT(base.back().orientation_rad, 0.5 * base.front().orientation_rad);
  sim::Scenario noisier = room;
  noisier.sensors.camera.center_white_px *= 2;
  noisier.sensors.camera.center_gm_px *= 2;
  sim::Scenario fewer = room;
  fewer.world.objects.resize(2);
  const auto n = SemanticPcrlb(noisier, t, motion), f = SemanticPcrlb(fewer, t, motion);
  for (size_t k = 1; k < t.size(); ++k) {
    EXPECT_GE(n[k].position_m, base[k].position_m) << t[k];
    EXPECT_GE(f[k].position_m, base[k].position_m) << t[k];
  }
  EXPECT_GT(n.back().position_m, 1.5 * base.back().position_m);
  // Without the drift (center_gm_px 0) the objects have no drift states (one of variance
  // 0 made the recursion singular, and the bound 0), and the bound is lower: less noise.
  sim::Scenario steadier = room;
  steadier.sensors.camera.center_gm_px = 0;
  const auto d = SemanticPcrlb(steadier, t, motion);
  for (size_t k = 1; k < t.size(); ++k) {
    EXPECT_GT(d[k].position_m, 0.001) << t[k];
    EXPECT_GT(d[k].orientation_rad, 1e-4) << t[k];
    EXPECT_LE(d[k].position_m, base[k].position_m * (1 + 1e-9)) << t[k];
  }
  EXPECT_LT(d.back().position_m, 0.9 * base.back().position_m);
  sim::Scenario kidnapped = room;
  kidnapped.trajectory.kidnaps.push_back({});
  EXPECT_THROW(SemanticPcrlb(kidnapped, t, motion), std::invalid_argument);
}

TEST_P(PcrlbMotionTest, TheSimulatorsVisibleBoxesGiveTheBoundItsOwnWouldGive) {
  // semloc run steps the bound with the boxes the simulator made for its detector; they
  // are the tracker's own, frame by frame, bit for bit.
  const sim::Scenario room = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  sim::Simulator simulator(room);
  const auto shared = MakeSemanticPcrlb(room, GetParam()), own = MakeSemanticPcrlb(room, GetParam());
  SensorFrame frame;
  int frames = 0;
  while (simulator.Next(&frame)) {
    ASSERT_NE(simulator.visible_boxes(), nullptr);
    const double t = simulator.truth().t;
    const PcrlbFrame a = shared->Step(t, simulator.visible_boxes()), b = own->Step(t, nullptr);
    ASSERT_EQ(a.position_m, b.position_m) << t;
    ASSERT_EQ(a.orientation_rad, b.orientation_rad) << t;
    ++frames;
  }
  EXPECT_EQ(frames, 91);  // 6 s at 15 Hz
}

// A beam at angle a from (x, y, theta) to the wall x = 10: r = (10 - x) / cos(theta + a),
// so dr/dx = -1 / cos, dr/dy = 0, dr/dtheta = r tan; a beam across a corner has none.
TEST(Pcrlb, RangeGradientIsTheGeometrysAndNoneAtAnEdge) {
  FloorPlan plan;
  plan.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  const sim::SegmentGrid world(plan, -1);
  const Eigen::Vector3d pose(4, 3, 0.2);
  const double a = 0.1, c = std::cos(0.3), r = 6 / c;
  const auto g = RangeGradient(world, pose, a, 0.3, 30);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->x(), -1 / c, 1e-12);
  EXPECT_NEAR(g->y(), 0, 1e-12);
  EXPECT_NEAR(g->z(), r * std::tan(0.3), 1e-9);
  // Aimed at the corner (10, 8): the range jumps from one wall to the other.
  EXPECT_FALSE(RangeGradient(world, {4, 3, 0}, std::atan2(5, 6), 0.3, 30).has_value());
  EXPECT_FALSE(RangeGradient(world, pose, a, 0.3, 5).has_value());  // no return within 5 m
}

// The laser bound: about a millimetre with 181 beams of 1 cm noise in a room. Four times
// the noise gives at most four times the bound (exactly four if the odometry told
// nothing), a quarter of the beams at most twice.
TEST(Pcrlb, LaserBoundScalesWithRangeNoiseAndBeams) {
  const sim::Scenario room = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  const std::vector<double> t = Times(10, room.duration_s);
  const auto base = LaserPcrlb(room, t);
  sim::Scenario noisier = room, fewer = room;
  noisier.sensors.laser.sigma_m *= 4;
  fewer.sensors.laser.beams = 46;  // a quarter, over the same field of view
  const auto n = LaserPcrlb(noisier, t), f = LaserPcrlb(fewer, t);
  EXPECT_LT(base.back().position_m, 2e-3);
  const double noise_ratio = n.back().position_m / base.back().position_m;
  const double beam_ratio = f.back().position_m / base.back().position_m;
  EXPECT_GT(noise_ratio, 3.0);  // measured 3.41
  EXPECT_LE(noise_ratio, 4.0 + 1e-9);
  EXPECT_GT(beam_ratio, 1.5);
  EXPECT_LE(beam_ratio, 2.0 * 1.05);  // 46 beams are not exactly a quarter of 181's information
  sim::Scenario blind = room;
  blind.sensors.laser.enabled = false;
  EXPECT_THROW(LaserPcrlb(blind, t), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(ImuAndOdometry, PcrlbMotionTest, ::testing::Values(PcrlbMotion::kImu, PcrlbMotion::kOdometry));

}  // namespace
}  // namespace semloc::harness
