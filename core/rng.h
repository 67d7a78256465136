// Seeded randomness. Every random source is an explicitly passed Rng derived from the
// run's seed and a stream name (OpenVINS style: one stream per sensor, so changing one
// sensor's noise does not reshuffle another's). The distributions are written here
// on top of the 64-bit Mersenne twister, std::mt19937_64's sequence (which the standard
// fixes), so a seed gives the same numbers with any standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

namespace semloc {

// A 64-bit seed for the named stream of a run.
uint64_t DeriveSeed(uint64_t run_seed, std::string_view stream);

// The polar method's scale of an accepted pair (u, v) with s = u^2 + v^2: the draws are
// u m and v m.
inline double PolarScale(double s) { return std::sqrt(-2.0 * std::log(s) / s); }

// count draws of Rng::Normal() made in two steps, so that the costly one can run in
// parallel: Rng::PlanNormals draws the uniforms and makes the polar method's rejections
// in order; Fill(out, begin, end) writes draws [begin, end) -- the logs and square roots --
// for any split of [0, count) into blocks. Bit for bit the draws of count calls.
struct NormalPlan {
  int count = 0;
  bool has_first = false;  // the stream's spare comes first
  double first = 0.0;
  std::vector<double> u, v, s;  // the accepted pairs, in order
  void Fill(double* out, int begin, int end) const;
};

// std::mt19937_64's sequence, bit for bit (the standard fixes it: the 10 000th output of
// a default-seeded engine is 9981545732273789042), with a refill of its 312 words that
// takes no branch. libstdc++'s branches on each word's low bit, which is random: the
// mispredictions made the refill a third of the odometry sampling's time.
class Mt19937_64 {
 public:
  explicit Mt19937_64(uint64_t seed);
  uint64_t operator()() {
    if (index_ >= kWords) Refill();
    uint64_t y = state_[index_++];
    y ^= (y >> 29) & 0x5555555555555555ULL;
    y ^= (y << 17) & 0x71d67fffeda60000ULL;
    y ^= (y << 37) & 0xfff7eee000000000ULL;
    return y ^ (y >> 43);
  }

 private:
  static constexpr int kWords = 312;
  void Refill();
  uint64_t state_[kWords];
  int index_;
};

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  Rng(uint64_t run_seed, std::string_view stream) : engine_(DeriveSeed(run_seed, stream)) {}

  // Inline: the filters' per-particle loops draw millions a second.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }    // [lo, hi)
  int UniformInt(int n);                  // {0, ..., n-1}, n > 0
  double Normal() {                       // N(0, 1), a pair at a time
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    return NormalPair();
  }
  double Normal(double sigma) { return sigma * Normal(); }
  // The uniforms of count calls of Normal(), drawn now, and the spare left as they leave it.
  void PlanNormals(int count, NormalPlan* plan);
  int Poisson(double lambda);             // lambda >= 0
  bool Bernoulli(double p) { return Uniform() < p; }
  uint64_t Bits() { return engine_(); }

 private:
  double NormalPair();  // the first of two draws; the second is kept as the spare
  void PolarPair(double* u, double* v, double* s);  // the uniforms of one accepted pair
  Mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace semloc
