// Unit tests of the pipeline's stages: spherical RANSAC, box tracking, MCL.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/angles.h"
#include "localization/frontend/box_tracker.h"
#include "localization/frontend/spherical_ransac.h"
#include "localization/mcl/semantic_mcl.h"
#include "localization/pipeline.h"

namespace semloc {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d m;
  m << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return m;
}

TEST(SphericalRansac, RecoversTheEssentialMatrixAndRejectsOutliers) {
  Rng rng(3);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t = Eigen::Vector3d(0.3, -0.1, 0.05);
  std::vector<Eigen::Vector3d> f1, f2;
  std::vector<bool> outlier;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-1, 2));  // all around: 360 deg
    if (p.norm() < 1) continue;
    Eigen::Vector3d q = R * p + t;
    const bool bad = rng.Bernoulli(0.2);
    if (bad) q = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    f1.push_back(p.normalized());
    f2.push_back(q.normalized());
    outlier.push_back(bad);
  }
  RansacOptions options;
  options.threshold_rad = 0.002;
  const RansacResult r = SphericalRansac(f1, f2, options, &rng);
  ASSERT_TRUE(r.ok);
  Eigen::Matrix3d expected = Skew(t) * R;
  expected /= expected.norm();
  Eigen::Matrix3d got = r.essential / r.essential.norm();
  if ((got - expected).norm() > (got + expected).norm()) got = -got;
  EXPECT_LT((got - expected).norm(), 1e-6);
  int wrong = 0;
  for (size_t i = 0; i < f1.size(); ++i) wrong += r.inlier[i] == outlier[i];
  EXPECT_LE(wrong, 2);  // an outlier may fall on its epipolar curve by chance
  // The error is angular: a bearing rotated off the epipolar plane by 0.01 rad scores ~0.01 / 2 per side.
  EXPECT_NEAR(GeodesicEpipolarError(Skew(Eigen::Vector3d::UnitX()), Eigen::Vector3d::UnitY(),
                                    Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY()),
              0.01, 1e-9);
}

TEST(BoxTracker, AssociatesSmoothsAndHandlesTheSeam) {
  const EquirectCamera cam{1920, 960};
  TrackerOptions options;
  BoxTracker tracker(cam, options);
  Rng rng(1);
  double err_raw = 0, err_track = 0;
  int n = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = k / 15.0;
    const double u_true = std::fmod(1800 + 60 * t, 1920);  // moving right across the seam at 60 px/s
    Detection d{"door", std::fmod(u_true + rng.Normal(10) + 1920, 1920), 480 + rng.Normal(10), 100, 200, 0.9};
    Detection other{"window", 600, 400, 80, 60, 0.8};
    tracker.Step(t, {d, other}, {Eigen::Vector2d(60, 0), std::nullopt});
    const auto confirmed = tracker.Confirmed();
    if (k < options.min_track_length - 1) {
      EXPECT_TRUE(confirmed.empty());
    }
    if (k >= 20) {
      ASSERT_EQ(confirmed.size(), 2u);
      for (const Track* tr : confirmed) {
        if (tr->class_name != "door") continue;
        err_track += std::abs(WrapPixels(tr->x[0] - u_true, 1920));
        err_raw += std::abs(WrapPixels(d.u - u_true, 1920));
        ++n;
      }
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_EQ(tracker.tracks().size(), 2u);  // one track each, through the seam
  EXPECT_LT(err_track, 0.5 * err_raw);     // the feature velocity lets the filter smooth the jitter
}

TEST(BoxTracker, CoastsThenDeletesAndRespectsTheThreeConditions) {
  const EquirectCamera cam{1920, 960};
  TrackerOptions options;
  options.max_missed_frames = 2;
  BoxTracker tracker(cam, options);
  const Detection d{"chair", 500, 500, 50, 50, 0.9};
  for (int k = 0; k < 3; ++k) tracker.Step(k / 15.0, {d}, {std::nullopt});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // Different label, far centre, different size: three new tracks, none associated.
  tracker.Step(3 / 15.0, {Detection{"table", 500, 500, 50, 50, 0.9}, Detection{"chair", 900, 500, 50, 50, 0.9},
                          Detection{"chair", 505, 500, 150, 50, 0.9}},
               {std::nullopt, std::nullopt, std::nullopt});
  EXPECT_EQ(tracker.tracks().size(), 4u);
  for (int k = 4; k < 8; ++k) tracker.Step(k / 15.0, {}, {});
  EXPECT_TRUE(tracker.tracks().empty());  // coasted 2 frames, then deleted
}

FloorPlan Room() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  const char* classes[] = {"door", "window", "board", "table", "chair", "door", "window"};
  const double xy[][2] = {{0, 2}, {5, 8}, {10, 4}, {3, 4}, {7, 3}, {6, 0}, {1, 8}};
  for (int i = 0; i < 7; ++i) {
    MapObject o;
    o.class_name = classes[i];
    o.x = xy[i][0], o.y = xy[i][1];
    p.objects.push_back(o);
  }
  return p;
}

std::vector<BearingObservation> Observe(const FloorPlan& map, double x, double y, double th) {
  std::vector<BearingObservation> z;
  for (const MapObject& o : map.objects) z.push_back({o.class_name, AngleDiff(std::atan2(o.y - y, o.x - x), th)});
  return z;
}

TEST(SemanticMcl, ConvergesFromGlobalInitialisationOnExactBearings) {
  const FloorPlan map = Room();
  MclOptions options;
  options.particles = 3000;
  SemanticMcl mcl(map, options);
  mcl.InitializeUniform();
  for (int k = 0; k < 30; ++k) {
    mcl.PredictImu({}, k * 0.1, (k + 1) * 0.1);  // standing still: diffusion only
    mcl.Update(Observe(map, 4.0, 5.5, 0.7));
    mcl.ResampleIfNeeded();
  }
  const PoseEstimate e = mcl.Estimate();
  EXPECT_NEAR(e.x, 4.0, 0.15);
  EXPECT_NEAR(e.y, 5.5, 0.15);
  EXPECT_NEAR(AngleDiff(e.theta, 0.7), 0.0, 0.05);
}

TEST(SemanticMcl, AFalsePositiveDoesNotKillTheTrueHypothesis) {
  const FloorPlan map = Room();
  for (Fusion fusion : {Fusion::kProduct, Fusion::kGeometricMean}) {
    MclOptions options;
    options.particles = 2000;
    options.fusion = fusion;
    options.alpha_fast = 0;
    SemanticMcl mcl(map, options);
    mcl.InitializeGaussian(4.0, 5.5, 0.7, 0.05, 0.02);
    auto z = Observe(map, 4.0, 5.5, 0.7);
    z.push_back({"chair", 2.5});  // no chair in that direction
    z.push_back({"board", -1.0});
    mcl.Update(z);
    EXPECT_GT(mcl.EffectiveSampleSize(), 100);  // weights did not all collapse
    mcl.ResampleIfNeeded();
    const PoseEstimate e = mcl.Estimate();
    EXPECT_NEAR(e.x, 4.0, 0.1);
    EXPECT_NEAR(e.y, 5.5, 0.1);
  }
}

TEST(SemanticMcl, ImuPredictionMovesParticlesByTheIntegratedMotion) {
  const FloorPlan map = Room();
  MclOptions options;
  options.particles = 500;
  options.gyro_noise_rad_sqrt_s = options.velocity_noise_m_s_sqrt_s = options.position_noise_m_sqrt_s = 0;
  options.initial_speed_sigma_m_s = 0;
  SemanticMcl mcl(map, options);
  mcl.InitializeGaussian(2, 2, kPi / 2, 0, 0);
  std::vector<ImuSample> imu;
  for (int i = 1; i <= 200; ++i) imu.push_back({i * 0.005, {0, 0, 0.5}, {1.0, 0, 9.81}});  // 1 m/s^2 forward, turning
  mcl.PredictImu(imu, 0.0, 1.0);
  // Analytic: heading pi/2 + 0.5 t; position = integral of integral of a(t).
  double x = 2, y = 2, vx = 0, vy = 0;
  for (int i = 0; i < 100000; ++i) {
    const double t = (i + 0.5) * 1e-5, h = kPi / 2 + 0.5 * t;
    vx += std::cos(h) * 1e-5, vy += std::sin(h) * 1e-5;
    x += vx * 1e-5, y += vy * 1e-5;
  }
  const PoseEstimate e = mcl.Estimate();
  EXPECT_NEAR(e.x, x, 2e-3);
  EXPECT_NEAR(e.y, y, 2e-3);
  EXPECT_NEAR(e.theta, kPi / 2 + 0.5, 1e-9);
}

TEST(Pipeline, NoDetectionsAndLongBlackoutsDoNotCrash) {
  const FloorPlan map = Room();
  PipelineOptions options;
  options.mcl.particles = 300;
  Pipeline pipeline(map, options);
  for (int k = 0; k < 100; ++k) {
    SensorFrame f;
    f.index = k;
    f.t = k / 15.0;
    if (k < 20 || k > 80) f.camera = CameraFrame{};  // frames 20..80: camera blackout
    const FrameEstimate e = pipeline.Process(f);
    EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y) && std::isfinite(e.pose.theta));
  }
}

}  // namespace
}  // namespace semloc
