#include "core/rng.h"

#include <cmath>

namespace semloc {
namespace {
uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

uint64_t DeriveSeed(uint64_t run_seed, std::string_view stream) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the stream name
  for (char c : stream) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return SplitMix64(SplitMix64(run_seed) ^ h);
}

int Rng::UniformInt(int n) {
  const int k = static_cast<int>(Uniform() * n);
  return k < n ? k : n - 1;
}

double Rng::NormalPair() {
  // Marsaglia's polar method.
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

int Rng::Poisson(double lambda) {
  if (lambda <= 0) return 0;
  if (lambda > 30) {  // normal approximation keeps the loop bounded
    const int k = static_cast<int>(std::lround(lambda + std::sqrt(lambda) * Normal()));
    return k < 0 ? 0 : k;
  }
  const double limit = std::exp(-lambda);  // Knuth
  int k = 0;
  double p = Uniform();
  while (p > limit) {
    ++k;
    p *= Uniform();
  }
  return k;
}

}  // namespace semloc
