// The 360-degree equirectangular camera model shared by the simulator and the
// pipeline.
//
// Camera frame: x forward (bearing 0), y left, z up. Bearing alpha is the azimuth
// atan2(y, x), positive to the left (counter-clockwise, like theta in the map frame).
// Elevation is atan2(z, hypot(x, y)).
//
// Image: W x H pixels, u to the right and v down, as in every real equirectangular
// image. The image centre u = W/2 is bearing 0 (the seed's convention: "the center of
// the image is set as 0 degrees"); moving right in the image turns clockwise, so
//     alpha = pi - 2*pi*u / W        (u = W/2 -> 0, u -> 0 is +pi, u -> W is -pi)
//     elev  = pi/2 - pi*v / H        (v = 0 is straight up)
// The design sketch wrote alpha = 360*u/W - 180 "positive to the left"; those two statements
// only agree for a mirrored image, so semloc keeps real image orientation and the
// counter-clockwise bearing (docs/architecture.md). The seam alpha = +-pi is u = 0 == W.
#pragma once

#include <Eigen/Core>

namespace semloc {

struct EquirectCamera {
  int width = 1920;
  int height = 960;

  double BearingFromU(double u) const;  // radians, [-pi, pi)
  double UFromBearing(double alpha) const;  // [0, W)
  double ElevationFromV(double v) const;
  double VFromElevation(double elevation) const;

  // Unit direction in the camera frame for pixel (u, v), and back.
  Eigen::Vector3d DirectionFromPixel(double u, double v) const;
  Eigen::Vector2d PixelFromDirection(const Eigen::Vector3d& direction_in_camera) const;

  // Radians per pixel horizontally.
  double RadPerPixel() const;
};

}  // namespace semloc
