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

Mt19937_64::Mt19937_64(uint64_t seed) : index_(kWords) {
  state_[0] = seed;  // [rand.eng.mers]: x_i = f (x_{i-1} xor (x_{i-1} >> (w - 2))) + i
  for (int i = 1; i < kWords; ++i)
    state_[i] = 6364136223846793005ULL * (state_[i - 1] ^ (state_[i - 1] >> 62)) + static_cast<uint64_t>(i);
}

void Mt19937_64::Refill() {
  constexpr int kShift = 156;                     // m
  constexpr uint64_t kUpper = ~uint64_t{0} << 31;  // the top w - r bits
  constexpr uint64_t kA = 0xb5026f5aa96619e9ULL;
  // x_k = x_{k+m} xor ((upper of x_k, lower of x_{k+1}) >> 1) xor (a when its low bit is set)
  const auto twist = [&](uint64_t here, uint64_t next, uint64_t far) {
    const uint64_t y = (here & kUpper) | (next & ~kUpper);
    return far ^ (y >> 1) ^ ((uint64_t{0} - (y & 1)) & kA);
  };
  uint64_t* x = state_;
  int k = 0;
  for (; k < kWords - kShift; ++k) x[k] = twist(x[k], x[k + 1], x[k + kShift]);
  for (; k < kWords - 1; ++k) x[k] = twist(x[k], x[k + 1], x[k + kShift - kWords]);
  x[kWords - 1] = twist(x[kWords - 1], x[0], x[kShift - 1]);
  index_ = 0;
}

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
  plan->u.resize(pairs), plan->v.resize(pairs), plan->s.resize(pairs);
  // PolarPair's loop without its branch: in rounds, each drawing as many points as pairs
  // are still missing -- no more than the serial loop would draw, since each takes at
  // least one -- every point written at the next free place and kept when it is inside
  // the disc. A round ends short of `pairs` unless all its points were kept, so the last
  // point drawn is the last pair's, as in the loop.
  double *pu = plan->u.data(), *pv = plan->v.data(), *ps = plan->s.data();
  for (int have = 0; have < pairs;) {
    for (int c = pairs - have; c > 0; --c) {
      const double u = 2.0 * Uniform() - 1.0;
      const double v = 2.0 * Uniform() - 1.0;
      const double s = u * u + v * v;
      pu[have] = u, pv[have] = v, ps[have] = s;
      have += (s < 1.0) & (s != 0.0);
    }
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
