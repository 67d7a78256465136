#include "core/angles.h"

namespace semloc {
namespace {
struct Resultant {
  double s = 0, c = 0, w = 0;
};
Resultant Sum(std::span<const double> angles, std::span<const double> weights) {
  Resultant r;
  for (size_t i = 0; i < angles.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    r.s += w * std::sin(angles[i]);
    r.c += w * std::cos(angles[i]);
    r.w += w;
  }
  return r;
}
}  // namespace

double CircularMean(std::span<const double> angles, std::span<const double> weights) {
  const Resultant r = Sum(angles, weights);
  if (r.s == 0 && r.c == 0) return 0.0;
  return std::atan2(r.s, r.c);
}

double MeanResultantLength(std::span<const double> angles, std::span<const double> weights) {
  const Resultant r = Sum(angles, weights);
  if (r.w <= 0) return 0.0;
  return std::hypot(r.s, r.c) / r.w;
}

}  // namespace semloc
