// Wheel odometry: the true body-frame motion between samples, decomposed into
// (rot1, trans, rot2) and perturbed by the odometry motion model of Probabilistic
// Robotics (Table 5.6): rot1 -= N(alpha1 rot1^2 + alpha2 trans^2), trans -=
// N(alpha3 trans^2 + alpha4 (rot1^2 + rot2^2)), rot2 -= N(alpha1 rot2^2 + alpha2
// trans^2) (variances), then integrated into the odometry-frame pose it reports.
#pragma once

#include "core/messages.h"
#include "core/rng.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

class OdometryModel {
 public:
  OdometryModel(const OdometrySpec& spec, uint64_t run_seed);
  // body_motion: (dx, dy, dtheta) in the frame of the previous sample.
  OdomSample Step(double t, const Eigen::Vector3d& body_motion);

 private:
  OdometrySpec spec_;
  Rng rng_;
  double x_ = 0, y_ = 0, theta_ = 0;
};

}  // namespace semloc::sim
