#include "core/equirect.h"

#include <gtest/gtest.h>

#include "core/angles.h"

namespace semloc {
namespace {

TEST(Equirect, CentreIsBearingZeroAndLeftIsPositive) {
  const EquirectCamera cam{1920, 960};
  EXPECT_NEAR(cam.BearingFromU(960), 0.0, 1e-12);
  EXPECT_NEAR(cam.BearingFromU(480), kPi / 2, 1e-12);    // left quarter: 90 deg CCW
  EXPECT_NEAR(cam.BearingFromU(1440), -kPi / 2, 1e-12);  // right quarter: 90 deg CW
  EXPECT_NEAR(cam.UFromBearing(kPi / 2), 480, 1e-9);
  EXPECT_NEAR(cam.ElevationFromV(480), 0.0, 1e-12);
  EXPECT_NEAR(cam.ElevationFromV(0), kPi / 2, 1e-12);
}

TEST(Equirect, PixelDirectionRoundTripAcrossTheSeam) {
  const EquirectCamera cam{1024, 512};
  for (double u : {0.25, 100.0, 511.5, 900.0, 1023.75}) {
    for (double v : {10.0, 256.0, 500.0}) {
      const Eigen::Vector2d px = cam.PixelFromDirection(cam.DirectionFromPixel(u, v));
      EXPECT_NEAR(px.x(), u, 1e-9);
      EXPECT_NEAR(px.y(), v, 1e-9);
    }
  }
  // Directly behind (bearing +-pi) is the seam u = 0.
  EXPECT_NEAR(cam.PixelFromDirection({-1, 1e-12, 0}).x(), 0.0, 1e-6);
}

TEST(Angles, WrapAndCircularMean) {
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(AngleDiff(0.1, -0.1 + kTwoPi), 0.2, 1e-12);
  const double a[] = {kPi - 0.1, -kPi + 0.1};
  EXPECT_NEAR(std::abs(CircularMean(a, {})), kPi, 1e-12);  // not 0, as an arithmetic mean would give
  const double w[] = {3, 1};
  const double b[] = {0.0, kPi / 2};
  EXPECT_NEAR(CircularMean(b, w), std::atan2(1.0, 3.0), 1e-12);
}

}  // namespace
}  // namespace semloc
