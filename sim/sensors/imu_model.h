// IMU: the noise-free gyro and accelerometer from the trajectory (angular rate and
// specific force f = R^T (a - g), g = (0, 0, -9.81)), then the Kalibr / OpenVINS noise
// model discretised at the sample period dt:
//   meas = true + bias + (density / sqrt(dt)) n,    bias += random_walk sqrt(dt) n.
#pragma once

#include "core/messages.h"
#include "core/rng.h"
#include "sim/motion/trajectory.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

inline constexpr double kGravity = 9.81;

ImuSample TrueImu(const MotionState& state);

class ImuModel {
 public:
  ImuModel(const ImuSpec& spec, uint64_t run_seed);
  ImuSample Measure(const MotionState& state);
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }

 private:
  ImuSpec spec_;
  Rng rng_;
  Eigen::Vector3d gyro_bias_, accel_bias_;
};

}  // namespace semloc::sim
