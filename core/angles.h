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
inline double WrapAngle(double a) {
  a = std::fmod(a + kPi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - kPi;
}

// Smallest signed difference a - b, in [-pi, pi).
inline double AngleDiff(double a, double b) { return WrapAngle(a - b); }

// Weighted circular mean: atan2(sum w sin, sum w cos). Weights may be unnormalised.
// Returns 0 for an empty or degenerate (resultant length 0) set.
double CircularMean(std::span<const double> angles, std::span<const double> weights);

// Mean resultant length R in [0, 1] of the weighted angles (1 = all equal).
double MeanResultantLength(std::span<const double> angles, std::span<const double> weights);

}  // namespace semloc
