// Angles and circular statistics. Map frame: x right, y up, theta counter-clockwise
// from +x, radians.
#pragma once

#include <cmath>
#include <numbers>
#include <span>

namespace semloc {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Wraps an angle to [-pi, pi).
// fmod(a + pi, 2 pi), moved into [0, 2 pi), minus pi. fmod is exact, so where |a + pi| <
// 4 pi (nearly every call) it is a + pi itself or a + pi - 2 pi, the latter exact too
// (Sterbenz): those take no call and give fmod's bits (tests/core/equirect_test.cc).
inline double WrapAngle(double a) {
  double x = a + kPi;
  if (x >= kTwoPi && x < 2 * kTwoPi) {
    x -= kTwoPi;
  } else if (!(x > -kTwoPi && x < kTwoPi)) {  // NaN and infinities too
    x = std::fmod(x, kTwoPi);
  }
  if (x < 0) x += kTwoPi;
  return x - kPi;
}

// Smallest signed difference a - b, in [-pi, pi).
inline double AngleDiff(double a, double b) { return WrapAngle(a - b); }

// Weighted circular mean: atan2(sum w sin, sum w cos). Weights may be unnormalised.
// Returns 0 for an empty or degenerate (resultant length 0) set.
double CircularMean(std::span<const double> angles, std::span<const double> weights);

// Mean resultant length R in [0, 1] of the weighted angles (1 = all equal).
double MeanResultantLength(std::span<const double> angles, std::span<const double> weights);

}  // namespace semloc
