#include "sim/sensors/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/angles.h"

namespace semloc::sim {
namespace {

FloorPlan Room(bool with_blocking_wall) {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  if (with_blocking_wall) p.walls.push_back({{{4, 2}, {4, 6}}, 3.0});
  MapObject plate;  // a thin plate facing the camera
  plate.class_name = "board";
  plate.x = 6.0;
  plate.y = 4.0;
  plate.z = 0.7;
  plate.size = {0.05, 1.0, 0.6};
  p.objects.push_back(plate);
  return p;
}

TEST(CameraModel, ProjectsAKnownBox) {
  const EquirectCamera cam{1920, 960};
  const Eigen::Vector3d camera_position(2, 4, 1.2);
  const auto box = ProjectBox(Room(false).objects[0], cam, camera_position, 0.0);
  ASSERT_TRUE(box);
  const double near_x = 6.0 - 0.025 - 2.0;
  EXPECT_NEAR(box->u, 960.0, 1e-6);
  EXPECT_NEAR(box->w, 2 * std::atan(0.5 / near_x) / cam.RadPerPixel(), 1e-6);
  // The extent of the 8 corners: the near corners are at horizontal distance hypot(near_x, 0.5).
  const double e_top = std::atan2(0.1, std::hypot(near_x, 0.5)), e_bottom = std::atan2(-0.5, std::hypot(near_x, 0.5));
  EXPECT_NEAR(box->v, (cam.VFromElevation(e_top) + cam.VFromElevation(e_bottom)) / 2, 1e-6);
  EXPECT_NEAR(box->h, (e_top - e_bottom) / kPi * 960, 1e-6);
  // Turned 90 degrees left, the box appears on the right (bearing -90 deg, u = 3W/4).
  const auto turned = ProjectBox(Room(false).objects[0], cam, camera_position, kPi / 2);
  ASSERT_TRUE(turned);
  EXPECT_NEAR(turned->u, 1440.0, 1e-6);
}

TEST(CameraModel, BoxBehindTheCameraStraddlesTheSeam) {
  const EquirectCamera cam{1920, 960};
  const auto ahead = ProjectBox(Room(false).objects[0], cam, {2, 4, 1.2}, 0.0);
  const auto behind = ProjectBox(Room(false).objects[0], cam, {2, 4, 1.2}, kPi);
  ASSERT_TRUE(ahead && behind);
  EXPECT_LT(std::min(behind->u, 1920 - behind->u), 1e-6);  // centre on the seam
  EXPECT_NEAR(behind->w, ahead->w, 1e-6);                    // full width, not split
  EXPECT_NEAR(cam.BearingFromU(behind->u + 1e-9), kPi - 1e-9 * cam.RadPerPixel(), 1e-6);
}

TEST(CameraModel, WallOccludesTheObject) {
  CameraSpec spec;
  for (bool blocked : {false, true}) {
    const FloorPlan plan = Room(blocked);
    const CollisionWorld world(plan);
    const auto boxes = VisibleBoxes(plan, world, spec, {2, 4, 1.2}, 0.0);
    EXPECT_EQ(boxes.size(), blocked ? 0u : 1u);
  }
}

TEST(CameraModel, InsideTheFootprintSeesNoBox) {
  MapObject table;
  table.x = 3, table.y = 3, table.size = {1.2, 0.6, 0.75};
  EXPECT_FALSE(ProjectBox(table, EquirectCamera{}, {3.1, 3.0, 1.2}, 0.0));
}

struct Jitter {
  std::vector<double> du, dw;
};

Jitter RunNoise(const CameraSpec& spec, int frames, double dt) {
  const FloorPlan plan = Room(false);
  DetectionNoise noise(spec, plan, {"door", "window", "board", "table", "chair"}, 42);
  TrueBox b;
  b.object = 0, b.u = 500, b.v = 480, b.w = 80, b.h = 60, b.apparent_size_deg = 20;
  Jitter j;
  for (int k = 0; k < frames; ++k) {
    const auto d = noise.Apply({b}, k * dt, 0.0);
    EXPECT_EQ(d.size(), 1u);
    if (d.empty()) continue;
    j.du.push_back(d[0].u - b.u);
    j.dw.push_back(d[0].w / b.w - 1);
  }
  return j;
}

double Mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double Var(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / (v.size() - 1);
}

CameraSpec NoMisses() {
  CameraSpec spec;
  spec.miss_base = spec.miss_small = 0;
  spec.false_positives_per_frame = 0;
  spec.confusion_rate = 0;
  return spec;
}

TEST(DetectionNoise, JitterHasTheConfiguredMeanAndVariance) {
  CameraSpec spec = NoMisses();
  spec.gm_tau_s = 0.05;  // frames 1 s apart: independent draws
  const Jitter j = RunNoise(spec, 20000, 1.0);
  const double var_u = spec.center_white_px * spec.center_white_px + spec.center_gm_px * spec.center_gm_px;
  EXPECT_NEAR(Mean(j.du), 0.0, 4 * std::sqrt(var_u / j.du.size()));
  EXPECT_NEAR(Var(j.du) / var_u, 1.0, 0.05);
  const double var_w = spec.size_white_frac * spec.size_white_frac + spec.size_gm_frac * spec.size_gm_frac;
  EXPECT_NEAR(Var(j.dw) / var_w, 1.0, 0.05);
}

TEST(DetectionNoise, GaussMarkovJitterIsTimeCorrelated) {
  CameraSpec spec = NoMisses();
  spec.center_white_px = 0;
  spec.gm_tau_s = 1.0;
  const Jitter j = RunNoise(spec, 20000, 0.1);
  double num = 0, den = 0;
  const double m = Mean(j.du);
  for (size_t i = 1; i < j.du.size(); ++i) num += (j.du[i] - m) * (j.du[i - 1] - m);
  for (double x : j.du) den += (x - m) * (x - m);
  EXPECT_NEAR(num / den, std::exp(-0.1), 0.02);  // lag-1 autocorrelation of a first-order GM process
}

TEST(DetectionNoise, MissesRiseAsTheBoxShrinksAndWithBlur) {
  CameraSpec spec;
  DetectionNoise noise(spec, Room(false), {"board"}, 1);
  EXPECT_GT(noise.MissProbability(2.5, 0), noise.MissProbability(10, 0));
  EXPECT_GT(noise.MissProbability(10, 0), noise.MissProbability(40, 0));
  EXPECT_GT(noise.MissProbability(10, 2.0), noise.MissProbability(10, 0.0));
  // Empirical rate matches the model.
  spec.false_positives_per_frame = 0;
  DetectionNoise n2(spec, Room(false), {"board"}, 3);
  TrueBox b;
  b.object = 0, b.u = 500, b.v = 480, b.w = 20, b.h = 20, b.apparent_size_deg = 4.0;
  int seen = 0;
  const int frames = 20000;
  for (int k = 0; k < frames; ++k) seen += static_cast<int>(n2.Apply({b}, k / 15.0, 0.0).size());
  EXPECT_NEAR(1.0 - double(seen) / frames, n2.MissProbability(4.0, 0.0), 0.01);
}

TEST(DetectionNoise, FalsePositivesArePoissonWithTheConfiguredMean) {
  CameraSpec spec = NoMisses();
  spec.false_positives_per_frame = 0.7;
  DetectionNoise noise(spec, Room(false), {"board"}, 5);
  long total = 0;
  const int frames = 20000;
  for (int k = 0; k < frames; ++k) total += static_cast<long>(noise.Apply({}, k / 15.0, 0.0).size());
  EXPECT_NEAR(double(total) / frames, 0.7, 0.03);
}

TEST(DetectionNoise, ConfusionMatrixRowIsFollowed) {
  CameraSpec spec = NoMisses();
  spec.confusion["board"] = {{"board", 0.7}, {"window", 0.3}};
  DetectionNoise noise(spec, Room(false), {"board", "window"}, 9);
  TrueBox b;
  b.object = 0, b.u = 500, b.v = 480, b.w = 80, b.h = 60, b.apparent_size_deg = 20;
  int window = 0;
  const int frames = 10000;
  for (int k = 0; k < frames; ++k) window += noise.Apply({b}, k / 15.0, 0.0)[0].class_name == "window";
  EXPECT_NEAR(double(window) / frames, 0.3, 0.02);
}

}  // namespace
}  // namespace semloc::sim
