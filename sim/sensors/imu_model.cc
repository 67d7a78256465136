#include "sim/sensors/imu_model.h"

#include <cmath>

namespace semloc::sim {

ImuSample TrueImu(const MotionState& m) {
  ImuSample s;
  s.t = m.t;
  s.gyro_rad_s = {0, 0, m.yaw_rate};
  const Eigen::Vector3d f_map = m.acceleration + Eigen::Vector3d(0, 0, kGravity);
  const double c = std::cos(m.yaw), sn = std::sin(m.yaw);
  s.accel_m_s2 = {c * f_map.x() + sn * f_map.y(), -sn * f_map.x() + c * f_map.y(), f_map.z()};
  return s;
}

ImuModel::ImuModel(const ImuSpec& spec, uint64_t run_seed)
    : spec_(spec), rng_(run_seed, "imu"), gyro_bias_(spec.gyro_bias_initial_rad_s),
      accel_bias_(spec.accel_bias_initial_m_s2) {}

ImuSample ImuModel::Measure(const MotionState& m) {
  const double dt = 1.0 / spec_.rate_hz;
  const double sg = spec_.gyro_noise_density_rad_s_sqrt_hz / std::sqrt(dt);
  const double sa = spec_.accel_noise_density_m_s2_sqrt_hz / std::sqrt(dt);
  const double sbg = spec_.gyro_random_walk_rad_s2_sqrt_hz * std::sqrt(dt);
  const double sba = spec_.accel_random_walk_m_s3_sqrt_hz * std::sqrt(dt);
  ImuSample s = TrueImu(m);
  for (int i = 0; i < 3; ++i) {
    s.gyro_rad_s[i] += gyro_bias_[i] + rng_.Normal(sg);
    s.accel_m_s2[i] += accel_bias_[i] + rng_.Normal(sa);
  }
  for (int i = 0; i < 3; ++i) {
    gyro_bias_[i] += rng_.Normal(sbg);
    accel_bias_[i] += rng_.Normal(sba);
  }
  return s;
}

}  // namespace semloc::sim
