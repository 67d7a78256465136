#include "sim/sensors/imu_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"

namespace semloc::sim {
namespace {

TrajectorySpec Loop() {
  TrajectorySpec spec;
  for (auto [x, y] : {std::pair{1.0, 1.0}, {9.0, 1.0}, {9.0, 7.0}, {1.0, 7.0}}) {
    Waypoint w;
    w.position = {x, y};
    spec.waypoints.push_back(w);
  }
  spec.gait.enabled = true;  // bob and sway too
  return spec;
}

TEST(ImuModel, NoiseFreeImuIntegratesBackToTheTrajectory) {
  const Trajectory traj(Loop(), 40);
  const double dt = 1e-3;
  MotionState m0 = traj.At(0);
  Eigen::Vector3d p = m0.position, v = m0.velocity;
  double yaw = m0.yaw;
  auto accel_map = [](const ImuSample& s, double heading) {
    const double c = std::cos(heading), sn = std::sin(heading);
    const Eigen::Vector3d f = s.accel_m_s2;
    return Eigen::Vector3d(c * f.x() - sn * f.y(), sn * f.x() + c * f.y(), f.z() - kGravity);
  };
  ImuSample prev = TrueImu(m0);
  double max_err = 0;
  for (int k = 1; k <= 20000; ++k) {  // 20 s, trapezoidal
    const ImuSample cur = TrueImu(traj.At(k * dt));
    const double yaw_next = yaw + 0.5 * (prev.gyro_rad_s.z() + cur.gyro_rad_s.z()) * dt;
    const Eigen::Vector3d a0 = accel_map(prev, yaw), a1 = accel_map(cur, yaw_next);
    p += v * dt + (2 * a0 + a1) / 6 * dt * dt;
    v += 0.5 * (a0 + a1) * dt;
    yaw = yaw_next;
    prev = cur;
    const MotionState truth = traj.At(k * dt);
    max_err = std::max(max_err, (p - truth.position).norm());
    ASSERT_NEAR(AngleDiff(yaw, truth.yaw), 0.0, 1e-6) << "t=" << k * dt;
  }
  EXPECT_LT(max_err, 0.01);
}

TEST(ImuModel, WhiteNoiseFollowsTheDiscreteDensity) {
  TrajectorySpec still;
  Waypoint w;
  w.position = {1, 1};
  still.waypoints = {w};
  const Trajectory traj(still, 100);
  ImuSpec spec;
  spec.gyro_random_walk_rad_s2_sqrt_hz = 0;
  spec.accel_random_walk_m_s3_sqrt_hz = 0;
  spec.gyro_bias_initial_rad_s = {0.01, -0.02, 0.005};
  ImuModel imu(spec, 11);
  const int n = 40000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d g = imu.Measure(traj.At(k / spec.rate_hz)).gyro_rad_s;
    sum += g;
    sum2 += g.cwiseProduct(g);
  }
  const Eigen::Vector3d mean = sum / n;
  const double sigma = spec.gyro_noise_density_rad_s_sqrt_hz * std::sqrt(spec.rate_hz);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean[i], spec.gyro_bias_initial_rad_s[i], 4 * sigma / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sum2[i] / n - mean[i] * mean[i]) / sigma, 1.0, 0.02);
  }
}

TEST(ImuModel, BiasRandomWalkGrowsWithSqrtTime) {
  TrajectorySpec still;
  Waypoint w;
  w.position = {1, 1};
  still.waypoints = {w};
  const Trajectory traj(still, 10);
  ImuSpec spec;
  double sum2 = 0;
  const int runs = 400, steps = 2000;  // 10 s each
  for (int r = 0; r < runs; ++r) {
    ImuModel imu(spec, 1000 + r);
    for (int k = 0; k < steps; ++k) imu.Measure(traj.At(k / spec.rate_hz));
    sum2 += imu.gyro_bias().squaredNorm() / 3;
  }
  const double expected = spec.gyro_random_walk_rad_s2_sqrt_hz * std::sqrt(steps / spec.rate_hz);
  EXPECT_NEAR(std::sqrt(sum2 / runs) / expected, 1.0, 0.06);
}

}  // namespace
}  // namespace semloc::sim
