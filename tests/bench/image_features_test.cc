#include "localization/frontend/image_features.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cmath>
#include <unordered_map>

#include "bench/harness/options.h"
#include "core/angles.h"
#include "core/error.h"
#include "localization/frontend/spherical_ransac.h"
#include "localization/localizer.h"
#include "sim/sensors/camera_model.h"
#include "sim/sensors/renderer.h"
#include "sim/simulator.h"
#include "sim/world/collision_world.h"
#include "test_util.h"

namespace semloc {
namespace {

class ImageFeaturesTest : public ::testing::Test {
 protected:
  sim::Scenario classroom_ = sim::LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/classroom.yaml");
  sim::ImageSpec spec_;  // 1024 x 512
  sim::EquirectRenderer renderer_{classroom_.world, spec_, 1};
  EquirectCamera grid_{spec_.width, spec_.height};

  cv::Mat Render(const Eigen::Vector3d& p, double yaw, cv::Mat* owner = nullptr) const {
    cv::Mat img;
    renderer_.Render(p, yaw, 0, &img, owner);
    return img;
  }
};

TEST_F(ImageFeaturesTest, TexturedSceneYieldsManyFeatures) {
  const cv::Mat img = Render({3.5, 4.1, 1.2}, 0.4);
  for (FeatureMethod m : {FeatureMethod::kAkaze, FeatureMethod::kOrb}) {
    ImageFeatureTracker tracker(m, {});
    StageTimes times;
    const auto f = tracker.Track(img, grid_, &times);
    EXPECT_GE(f.size(), 1000u) << FeatureMethodName(m);  // max_features is 1500
    EXPECT_EQ(times.Stats("features_detect").count, 1u);
    EXPECT_EQ(times.Stats("features_describe").count, 1u);
  }
}

TEST_F(ImageFeaturesTest, TheFrontEndGivesTheSameFeaturesOnOneOpenCvThreadAsOnTwo) {
  // OpenCV parallelises AKAZE's scale space and ORB's pyramid (cv::parallel_for_); the
  // features must not depend on it, so that a run's bytes do not depend on the cores.
  const cv::Mat a = Render({3.5, 4.1, 1.2}, 0.4), b = Render({3.6, 4.15, 1.2}, 0.45);
  const int threads = cv::getNumThreads();
  for (FeatureMethod m : {FeatureMethod::kAkaze, FeatureMethod::kOrb}) {
    std::vector<std::vector<FeatureObservation>> runs;
    for (int n : {1, 2}) {
      cv::setNumThreads(n);
      ImageFeatureTracker tracker(m, {});
      StageTimes times;
      tracker.Track(a, grid_, &times);
      runs.push_back(tracker.Track(b, grid_, &times));
    }
    ASSERT_EQ(runs[0].size(), runs[1].size()) << FeatureMethodName(m);
    ASSERT_GT(runs[0].size(), 500u);
    for (size_t i = 0; i < runs[0].size(); ++i) {
      ASSERT_EQ(runs[0][i].id, runs[1][i].id) << i;
      ASSERT_EQ(runs[0][i].u, runs[1][i].u) << i;
      ASSERT_EQ(runs[0][i].v, runs[1][i].v) << i;
    }
  }
  cv::setNumThreads(threads);
}

TEST_F(ImageFeaturesTest, RansacOnRenderedFramesRecoversTheKnownMotion) {
  // Camera 1 at p1 heading yaw1, camera 2 moved 0.35 m and turned 0.12 rad.
  const Eigen::Vector3d p1(2.0, 1.6, 1.2), p2(2.3, 1.78, 1.2);
  const double yaw1 = 0.2, yaw2 = 0.32;
  // x2 = R x1 + t with R = Rz(yaw1 - yaw2), t along Rz(-yaw2) (p1 - p2).
  const Eigen::Matrix3d R_true = Eigen::AngleAxisd(yaw1 - yaw2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t_true =
      (Eigen::AngleAxisd(-yaw2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * (p1 - p2)).normalized();
  Eigen::Matrix3d t_cross;
  t_cross << 0, -t_true.z(), t_true.y(), t_true.z(), 0, -t_true.x(), -t_true.y(), t_true.x(), 0;
  const Eigen::Matrix3d E_true = t_cross * R_true;
  // Tolerances per method: ORB keypoints come from a 1.2-step pyramid and are located
  // more coarsely than AKAZE's (measured: 58% vs 85% of its matches within 0.004 rad of
  // the true epipolar curves; rotation error 0.0046 vs 0.0015 rad).
  struct Case {
    FeatureMethod method;
    double min_inlier_ratio, max_rotation_rad, max_direction_rad;
  };
  for (const Case& c : {Case{FeatureMethod::kAkaze, 0.8, 0.003, 0.05}, Case{FeatureMethod::kOrb, 0.5, 0.01, 0.1}}) {
    const FeatureMethod m = c.method;
    ImageFeatureTracker tracker(m, {});
    StageTimes times;
    const auto a = tracker.Track(Render(p1, yaw1), grid_, &times);
    const auto b = tracker.Track(Render(p2, yaw2), grid_, &times);
    std::unordered_map<int64_t, Eigen::Vector3d> first;
    for (const auto& f : a) first[f.id] = f.bearing;
    std::vector<Eigen::Vector3d> f1, f2;
    for (const auto& f : b) {
      if (auto it = first.find(f.id); it != first.end()) {
        f1.push_back(it->second);
        f2.push_back(f.bearing);
      }
    }
    ASSERT_GE(f1.size(), 200u) << FeatureMethodName(m);
    Rng rng(1, "test");
    RansacOptions options;
    options.threshold_rad = 0.004;  // ~0.65 px at 1024 px
    const RansacResult r = SphericalRansac(f1, f2, options, &rng);
    ASSERT_TRUE(r.ok);
    int consistent = 0;  // matches that agree with the true motion
    for (size_t i = 0; i < f1.size(); ++i) consistent += GeodesicEpipolarError(E_true, f1[i], f2[i]) < 0.004;
    EXPECT_GT(consistent, c.min_inlier_ratio * f1.size()) << FeatureMethodName(m) << ": " << consistent;
    EXPECT_GT(r.inliers, 0.9 * consistent) << FeatureMethodName(m);  // RANSAC finds that consensus
    const RelativePose pose = DecomposeEssential(r.essential, f1, f2, r.inlier);
    const double rotation_error = Eigen::AngleAxisd(pose.rotation * R_true.transpose()).angle();
    const double direction_error = std::acos(std::clamp(pose.translation.dot(t_true), -1.0, 1.0));
    EXPECT_LT(rotation_error, c.max_rotation_rad) << FeatureMethodName(m);
    EXPECT_LT(direction_error, c.max_direction_rad) << FeatureMethodName(m);
    std::printf("%s: %zu matches, %d consistent, %d RANSAC inliers, rotation error %.5f rad, direction %.4f rad\n",
                FeatureMethodName(m), f1.size(), consistent, r.inliers, rotation_error, direction_error);
  }
}

TEST_F(ImageFeaturesTest, FeaturesInAWallObjectsBoxBelongToIt) {
  // Boards and windows fill their boxes; the features tagged by such a box must lie on
  // the object itself (the owner image says what each pixel shows).
  const sim::CollisionWorld world(classroom_.world);
  sim::CameraSpec camera_spec;
  camera_spec.width = spec_.width;
  camera_spec.height = spec_.height;
  int tagged = 0, on_object = 0;
  for (const Eigen::Vector3d& pose : {Eigen::Vector3d(5.0, 5.5, 1.4), Eigen::Vector3d(5.0, 2.5, -1.6),
                                      Eigen::Vector3d(8.0, 4.0, 0.0)}) {
    const Eigen::Vector3d cam_pos(pose.x(), pose.y(), 1.2);
    cv::Mat owner;
    const cv::Mat img = Render(cam_pos, pose.z(), &owner);
    ImageFeatureTracker tracker(FeatureMethod::kAkaze, {});
    StageTimes times;
    const auto features = tracker.Track(img, grid_, &times);
    for (const sim::TrueBox& b : sim::VisibleBoxes(classroom_.world, world, camera_spec, cam_pos, pose.z())) {
      const std::string& cls = classroom_.world.objects[b.object].class_name;
      if ((cls != "board" && cls != "window") || b.visible_fraction < 1.0) continue;
      const Detection d{cls, b.u, b.v, b.w, b.h, 1.0};
      for (const auto& f : features) {
        if (!InsideBox(d, f.u, f.v, spec_.width)) continue;
        ++tagged;
        on_object += owner.at<int32_t>(static_cast<int>(f.v), static_cast<int>(f.u)) == b.object;
      }
    }
  }
  ASSERT_GE(tagged, 50);
  EXPECT_GE(on_object, 0.9 * tagged) << on_object << " of " << tagged;
}

TEST(ImagePipeline, SameSeedSameEstimatesAndOptionsAreChecked) {
  std::string yaml = semloc::testing::RoomScenarioYaml();
  yaml = testing::Replace(yaml, "  features: {}", "  images: {width: 256, height: 128}");
  yaml = testing::Replace(yaml, "localization: {}", "localization: {features: orb}");
  const sim::Scenario s = sim::ParseScenario(yaml, "room.yaml");
  const PipelineOptions options = harness::ReadPipelineOptions(s);
  EXPECT_TRUE(options.feature_points);
  EXPECT_EQ(options.features, FeatureMethod::kOrb);
  std::vector<FrameEstimate> runs[2];
  for (auto& run : runs) {
    sim::Simulator simulator(s);
    const std::unique_ptr<Localizer> pipeline = MakeLocalizer(s.world, options);
    SensorFrame frame;
    while (simulator.Next(&frame)) {
      ASSERT_FALSE(frame.camera->image.empty());
      run.push_back(pipeline->Process(frame));
    }
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  int with_inliers = 0;
  for (size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].pose.x, runs[1][i].pose.x);
    EXPECT_EQ(runs[0][i].pose.theta, runs[1][i].pose.theta);
    EXPECT_EQ(runs[0][i].inliers, runs[1][i].inliers);
    with_inliers += runs[0][i].inliers > 8;
  }
  EXPECT_GT(with_inliers, 0.9 * runs[0].size());

  // Image features without images, and unknown methods, are errors naming the key.
  auto error_of = [](const std::string& text) {
    try {
      harness::ReadPipelineOptions(sim::ParseScenario(text, "room.yaml"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string no_images = semloc::testing::RoomScenarioYaml();
  no_images = testing::Replace(no_images, "localization: {}", "localization: {features: akaze}");
  EXPECT_NE(error_of(no_images).find("localization.features"), std::string::npos) << error_of(no_images);
  EXPECT_NE(error_of(no_images).find("sensors.images"), std::string::npos);
  std::string unknown = yaml;
  unknown = testing::Replace(unknown, "features: orb", "features: sift");
  EXPECT_NE(error_of(unknown).find("expected 'akaze', 'orb' or 'synthetic'"), std::string::npos) << error_of(unknown);
}

}  // namespace
}  // namespace semloc
