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

void Rng::PolarPair(double* u, double* v, double* s) {
  // Marsaglia's polar method: a uniform point in the unit disc.
  do {
    *u = 2.0 * Uniform() - 1.0;
    *v = 2.0 * Uniform() - 1.0;
    *s = *u * *u + *v * *v;
  } while (*s >= 1.0 || *s == 0.0);
}

double Rng::NormalPair() {
  double u, v, s;
  PolarPair(&u, &v, &s);
  const double m = PolarScale(s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

void Rng::PlanNormals(int count, NormalPlan* plan) {
  plan->count = count > 0 ? count : 0;
  plan->has_first = false;
  plan->u.clear(), plan->v.clear(), plan->s.clear();
  int left = plan->count;
  if (left > 0 && has_spare_) {
    has_spare_ = false;
    plan->has_first = true;
    plan->first = spare_;
    --left;
  }
  const int pairs = (left + 1) / 2;
  plan->u.reserve(pairs), plan->v.reserve(pairs), plan->s.reserve(pairs);
  for (int p = 0; p < pairs; ++p) {
    double u, v, s;
    PolarPair(&u, &v, &s);
    plan->u.push_back(u), plan->v.push_back(v), plan->s.push_back(s);
  }
  if (left % 2 == 1) {  // the last pair's second draw is left as the spare
    spare_ = plan->v.back() * PolarScale(plan->s.back());
    has_spare_ = true;
  }
}

void NormalPlan::Fill(double* out, int begin, int end) const {
  int k = begin < 0 ? 0 : begin;
  end = end < count ? end : count;
  if (k == 0 && k < end && has_first) out[k++] = first;
  const int offset = has_first ? 1 : 0;
  while (k < end) {
    const int j = k - offset, p = j / 2;
    const double m = PolarScale(s[p]);
    if (j % 2 == 0) {
      out[k++] = u[p] * m;
      if (k < end) out[k++] = v[p] * m;
    } else {
      out[k++] = v[p] * m;
    }
  }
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
