#include "core/equirect.h"

#include <cmath>

#include "core/angles.h"

namespace semloc {

double EquirectCamera::BearingFromU(double u) const { return WrapAngle(kPi - kTwoPi * u / width); }

double EquirectCamera::UFromBearing(double alpha) const {
  double u = (kPi - WrapAngle(alpha)) / kTwoPi * width;
  if (u >= width) u -= width;
  if (u < 0) u += width;
  return u;
}

double EquirectCamera::ElevationFromV(double v) const { return kPi / 2 - kPi * v / height; }

double EquirectCamera::VFromElevation(double elevation) const {
  return (kPi / 2 - elevation) / kPi * height;
}

Eigen::Vector3d EquirectCamera::DirectionFromPixel(double u, double v) const {
  const double a = BearingFromU(u);
  const double e = ElevationFromV(v);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

Eigen::Vector2d EquirectCamera::PixelFromDirection(const Eigen::Vector3d& d) const {
  const double a = std::atan2(d.y(), d.x());
  const double e = std::atan2(d.z(), std::hypot(d.x(), d.y()));
  return {UFromBearing(a), VFromElevation(e)};
}

double EquirectCamera::RadPerPixel() const { return kTwoPi / width; }

}  // namespace semloc
