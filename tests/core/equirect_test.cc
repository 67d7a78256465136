#include "core/equirect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"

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

// WrapAngle and PositiveFmod without fmod where |x| < 2 period give the bits of the plain definition
// everywhere: the edges of each branch, their neighbours, wide and random angles, NaN, Inf.
TEST(Angles, WrapAngleAndPositiveFmodAreTheFmodDefinitionBitForBit) {
  auto plain = [](double a) {
    a = std::fmod(a + kPi, kTwoPi);
    if (a < 0) a += kTwoPi;
    return a - kPi;
  };
  std::vector<double> angles = {0.0, -0.0, kPi, -kPi, kTwoPi, -kTwoPi, 3 * kPi, -3 * kPi, 5 * kPi, 1e300, -1e300,
                                INFINITY, -INFINITY, std::nan(""), 5e-324, -5e-324};
  for (const double edge : {-3 * kPi, -kPi, kPi, 3 * kPi, 7 * kPi}) {
    double below = edge, above = edge;
    for (int k = 0; k < 64; ++k) {
      angles.push_back(below = std::nextafter(below, -INFINITY));
      angles.push_back(above = std::nextafter(above, INFINITY));
    }
  }
  Rng rng(5);
  for (int i = 0; i < 200000; ++i) angles.push_back(rng.Uniform(-20, 20) * std::pow(10.0, rng.UniformInt(6) - 2));
  for (const double a : angles) {
    const double got = WrapAngle(a), want = plain(a);
    ASSERT_TRUE(std::memcmp(&got, &want, sizeof got) == 0 || (std::isnan(got) && std::isnan(want)))
        << std::hexfloat << a << ": " << got << " vs " << want;
  }
  // The same for a period of pixels (the box tracker's wrap of an equirectangular width).
  for (const double period : {1920.0, 1023.0}) {
    std::vector<double> xs = {0.0, -0.0, period, -period, 2 * period, -2 * period, 3 * period, INFINITY, std::nan("")};
    for (const double edge : {-period, 0.0, period, 2 * period}) {
      double below = edge, above = edge;
      for (int k = 0; k < 64; ++k) {
        xs.push_back(below = std::nextafter(below, -INFINITY));
        xs.push_back(above = std::nextafter(above, INFINITY));
      }
    }
    for (int i = 0; i < 100000; ++i) xs.push_back(rng.Uniform(-5, 5) * period);
    for (const double x : xs) {
      double want = std::fmod(x, period);
      if (want < 0) want += period;
      const double got = PositiveFmod(x, period);
      ASSERT_TRUE(std::memcmp(&got, &want, sizeof got) == 0 || (std::isnan(got) && std::isnan(want)))
          << std::hexfloat << x << " mod " << period << ": " << got << " vs " << want;
    }
  }
}

// The filters' outputs must not depend on whether the compiler joins a cos and a sin of
// one angle into one sincos call (it does where it can prove the angle is the same value,
// docs/performance.md): the C library's sincos gives the bits of its sin and cos.
TEST(Angles, SincosIsSinAndCosBitForBit) {
  std::vector<double> angles = {0.0, -0.0, kPi, -kPi, 1e300, -1e300, 5e-324, INFINITY, -INFINITY, std::nan("")};
  Rng rng(6);
  for (int i = 0; i < 300000; ++i) angles.push_back(rng.Uniform(-20, 20) * std::pow(10.0, rng.UniformInt(9) - 3));
  for (int e = -1074; e < 1024; e += 3) angles.push_back(std::ldexp(1.5, e));
  for (const double a : angles) {
    volatile double va = a;  // two loads: the compiler cannot join the two calls below
    double s, c;
    ::sincos(va, &s, &c);
    const double s1 = std::sin(va), c1 = std::cos(va);
    ASSERT_TRUE((std::memcmp(&s, &s1, sizeof s) == 0 && std::memcmp(&c, &c1, sizeof c) == 0) ||
                (std::isnan(s) && std::isnan(s1) && std::isnan(c) && std::isnan(c1)))
        << std::hexfloat << a << ": sincos " << s << ", " << c << " vs " << s1 << ", " << c1;
  }
}

}  // namespace
}  // namespace semloc
