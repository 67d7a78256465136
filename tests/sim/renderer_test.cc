#include "sim/sensors/renderer.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>

#include "core/angles.h"
#include "sim/sensors/camera_model.h"
#include "sim/world/collision_world.h"
#include "test_util.h"

namespace semloc::sim {
namespace {

int OwnerAt(const cv::Mat& owner, const EquirectCamera& cam, const Eigen::Vector3d& direction_in_camera) {
  const Eigen::Vector2d px = cam.PixelFromDirection(direction_in_camera);
  const int u = std::min(cam.width - 1, static_cast<int>(px.x()));
  const int v = std::min(cam.height - 1, static_cast<int>(px.y()));
  return owner.at<int32_t>(v, u);
}

Eigen::Vector3d ToCamera(const Eigen::Vector3d& world_direction, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * world_direction.x() + s * world_direction.y(), -s * world_direction.x() + c * world_direction.y(),
          world_direction.z()};
}

class RendererTest : public ::testing::Test {
 protected:
  Scenario scenario_ = ParseScenario(semloc::testing::RoomScenarioYaml(), "room.yaml");
  ImageSpec spec_;
};

TEST_F(RendererTest, PixelsInKnownDirectionsShowTheExpectedSurface) {
  EquirectRenderer renderer(scenario_.world, spec_, 1);
  const Eigen::Vector3d cam_pos(5, 4, 1.2);
  const double yaw = 0.3;
  cv::Mat bgr, owner;
  renderer.Render(cam_pos, yaw, 0, &bgr, &owner);
  ASSERT_EQ(bgr.rows, 512);
  ASSERT_EQ(bgr.cols, 1024);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  const EquirectCamera cam = renderer.camera();
  EXPECT_EQ(owner.at<int32_t>(0, 100), EquirectRenderer::kCeiling);
  EXPECT_EQ(owner.at<int32_t>(511, 700), EquirectRenderer::kFloor);
  // Level towards the wall y = 0 (nothing in between), and 40 degrees down: the floor
  // 1.43 m away, in front of the wall 4 m away.
  EXPECT_EQ(OwnerAt(owner, cam, ToCamera({0, -1, 0}, yaw)), EquirectRenderer::kWall);
  EXPECT_EQ(OwnerAt(owner, cam, ToCamera({0, -std::cos(0.7), -std::sin(0.7)}, yaw)), EquirectRenderer::kFloor);
  // Aimed at each object's centre: that object (the door and board sit in walls, the
  // table is seen from above).
  for (size_t k = 0; k < scenario_.world.objects.size(); ++k) {
    const MapObject& o = scenario_.world.objects[k];
    const Eigen::Vector3d centre(o.x, o.y, o.z + o.size.z() / 2);
    EXPECT_EQ(OwnerAt(owner, cam, ToCamera(centre - cam_pos, yaw)), static_cast<int>(k)) << o.class_name;
  }
}

TEST_F(RendererTest, BoxesOfTheDetectorLineUpWithTheObjectsPixels) {
  const Scenario classroom = LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/classroom.yaml");
  EquirectRenderer renderer(classroom.world, spec_, 1);
  const CollisionWorld world(classroom.world);
  CameraSpec camera_spec;
  camera_spec.width = 1024;
  camera_spec.height = 512;
  int checked = 0, on_object = 0;
  for (const Eigen::Vector3d& pose : {Eigen::Vector3d(1.2, 1.2, 0.4), Eigen::Vector3d(8.8, 3.9, 2.5),
                                      Eigen::Vector3d(5.0, 6.8, -1.0)}) {
    const Eigen::Vector3d cam_pos(pose.x(), pose.y(), 1.2);
    cv::Mat bgr, owner;
    renderer.Render(cam_pos, pose.z(), 0, &bgr, &owner);
    for (const TrueBox& b : VisibleBoxes(classroom.world, world, camera_spec, cam_pos, pose.z())) {
      if (b.visible_fraction < 1.0 || b.w < 6 || b.h < 6) continue;  // fully visible boxes only
      ++checked;
      on_object += owner.at<int32_t>(static_cast<int>(b.v), static_cast<int>(b.u)) == b.object;
    }
  }
  ASSERT_GE(checked, 20);
  EXPECT_GE(on_object, checked * 0.95) << on_object << " of " << checked << " box centres show their object";
}

TEST_F(RendererTest, SameInputsSameBytesAndNoiseIsPerFrame) {
  cv::Mat a, b, c;
  EquirectRenderer plain(scenario_.world, spec_, 3);
  plain.Render({2, 2, 1.2}, 0.5, 0, &a);
  plain.Render({2, 2, 1.2}, 0.5, 9, &b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);  // without noise the frame index does not matter
  EquirectRenderer other_seed(scenario_.world, spec_, 4);
  other_seed.Render({2, 2, 1.2}, 0.5, 0, &c);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1) / a.total(), 10);  // textures are seeded

  ImageSpec noisy = spec_;
  noisy.noise_sigma = 4;
  noisy.brightness_change = 0.2;
  EquirectRenderer r(scenario_.world, noisy, 3);
  cv::Mat n0, n0_again, n1;
  r.Render({2, 2, 1.2}, 0.5, 0, &n0);
  r.Render({2, 2, 1.2}, 0.5, 0, &n0_again);
  r.Render({2, 2, 1.2}, 0.5, 1, &n1);
  EXPECT_EQ(cv::norm(n0, n0_again, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(n0, n1, cv::NORM_L1) / n0.total(), 1.0);
  // Noise of sigma 4 around the noise-free image (up to the frame's gain).
  cv::Mat diff;
  cv::absdiff(n0, a, diff);
  EXPECT_GT(cv::mean(diff)[0], 2.0);
}

TEST_F(RendererTest, TextureFollowsTheSurfaceAsTheCameraTurns) {
  // A pure rotation by exactly one pixel column shifts the image by one column.
  EquirectRenderer renderer(scenario_.world, spec_, 1);
  cv::Mat a, b;
  const double step = 2 * kPi / spec_.width;
  renderer.Render({4, 3, 1.2}, 0.2, 0, &a);
  renderer.Render({4, 3, 1.2}, 0.2 + step, 0, &b);
  // Turning left moves the scene right in the image: b's column i+1 is a's column i.
  const cv::Mat a_cols = a.colRange(0, spec_.width - 1), b_cols = b.colRange(1, spec_.width);
  cv::Mat diff;
  cv::absdiff(a_cols, b_cols, diff);
  EXPECT_LT(cv::mean(diff)[0], 1.0);
}

}  // namespace
}  // namespace semloc::sim
