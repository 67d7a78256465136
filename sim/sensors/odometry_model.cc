#include "sim/sensors/odometry_model.h"

#include <cmath>

#include "core/angles.h"

namespace semloc::sim {

OdometryModel::OdometryModel(const OdometrySpec& spec, uint64_t run_seed) : spec_(spec), rng_(run_seed, "odometry") {}

OdomSample OdometryModel::Step(double t, const Eigen::Vector3d& m) {
  const double trans = std::hypot(m.x(), m.y());
  const double rot1 = trans > 1e-6 ? std::atan2(m.y(), m.x()) : 0.0;
  const double rot2 = AngleDiff(m.z(), rot1);
  const double r1 = rot1 - rng_.Normal(std::sqrt(spec_.alpha1 * rot1 * rot1 + spec_.alpha2 * trans * trans));
  const double tr = trans - rng_.Normal(std::sqrt(spec_.alpha3 * trans * trans +
                                                  spec_.alpha4 * (rot1 * rot1 + rot2 * rot2)));
  const double r2 = rot2 - rng_.Normal(std::sqrt(spec_.alpha1 * rot2 * rot2 + spec_.alpha2 * trans * trans));
  x_ += tr * std::cos(theta_ + r1);
  y_ += tr * std::sin(theta_ + r1);
  theta_ = WrapAngle(theta_ + r1 + r2);
  return {t, x_, y_, theta_};
}

}  // namespace semloc::sim
