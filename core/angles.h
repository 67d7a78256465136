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
// std::fmod(x, period) moved into [0, period) (period > 0). fmod is exact, so where
// |x| < 2 period (nearly every call) it is x itself or x - period, the latter exact too
// (Sterbenz): those take no call and give fmod's bits (tests/core/equirect_test.cc).
inline double PositiveFmod(double x, double period) {
  if (x >= period && x < 2 * period) {
    x -= period;
  } else if (!(x > -period && x < period)) {  // NaN and infinities too
    x = std::fmod(x, period);
  }
  if (x < 0) x += period;
  return x;
}

inline double WrapAngle(double a) { return PositiveFmod(a + kPi, kTwoPi) - kPi; }

// Smallest signed difference a - b, in [-pi, pi).
inline double AngleDiff(double a, double b) { return WrapAngle(a - b); }

// Weighted circular mean: atan2(sum w sin, sum w cos). Weights may be unnormalised.
// Returns 0 for an empty or degenerate (resultant length 0) set.
double CircularMean(std::span<const double> angles, std::span<const double> weights);

// Mean resultant length R in [0, 1] of the weighted angles (1 = all equal).
double MeanResultantLength(std::span<const double> angles, std::span<const double> weights);

}  // namespace semloc
