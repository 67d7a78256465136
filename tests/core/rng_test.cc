#include "core/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace semloc {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A plan of count draws, filled in blocks of `block`, is count calls of Normal() bit for
// bit, and leaves the stream where those calls leave it (the spare included).
void ExpectPlanIsSerial(uint64_t seed, int spare_first, int count, int block) {
  Rng serial(seed), planned(seed);
  for (int k = 0; k < spare_first; ++k) serial.Normal(), planned.Normal();
  std::vector<double> want(count), got(count, -99.0);
  for (double& w : want) w = serial.Normal();
  NormalPlan plan;
  planned.PlanNormals(count, &plan);
  for (int b = count; b > 0; b -= block) plan.Fill(got.data(), std::max(0, b - block), b);  // last block first
  for (int k = 0; k < count; ++k)
    ASSERT_TRUE(SameBits(got[k], want[k])) << "draw " << k << " of " << count << ": " << got[k] << " vs " << want[k];
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(SameBits(planned.Normal(), serial.Normal())) << "draw after the plan " << k;
  EXPECT_TRUE(SameBits(planned.Uniform(), serial.Uniform()));
}

TEST(NormalPlan, IsCountCallsOfNormalForAnySplitAndSpare) {
  for (int spare_first : {0, 1, 2, 3})
    for (int count : {0, 1, 2, 3, 7, 8, 1001})
      for (int block : {1, 2, 3, 64, 5000}) ExpectPlanIsSerial(17 + count, spare_first, count, block);
}

// The engine is std::mt19937_64's sequence: the standard's check value, then word for
// word against the library's engine over many refills, for several seeds, and a copy
// goes on where its original does.
TEST(Mt19937_64, IsTheStandardEngineWordForWord) {
  Mt19937_64 standard(5489);  // std::mt19937_64::default_seed
  uint64_t v = 0;
  for (int k = 0; k < 10000; ++k) v = standard();
  EXPECT_EQ(v, 9981545732273789042ULL);  // [rand.predef]
  const uint64_t seeds[] = {0, 1, 42, ~uint64_t{0}, DeriveSeed(7, "imu")};
  for (uint64_t seed : seeds) {
    Mt19937_64 ours(seed);
    std::mt19937_64 theirs(seed);
    for (int k = 0; k < 312 * 20 + 7; ++k) ASSERT_EQ(ours(), theirs()) << "seed " << seed << " word " << k;
    Mt19937_64 copy = ours;
    for (int k = 0; k < 1000; ++k) ASSERT_EQ(copy(), ours()) << "seed " << seed << " word " << k;
  }
}

TEST(NormalPlan, DrawsAreStandardNormal) {
  Rng rng(3);
  NormalPlan plan;
  const int n = 200000;
  rng.PlanNormals(n, &plan);
  std::vector<double> z(n);
  plan.Fill(z.data(), 0, n);
  double m = 0, m2 = 0;
  for (double v : z) m += v, m2 += v * v;
  m /= n, m2 /= n;
  EXPECT_NEAR(m, 0.0, 4.0 / std::sqrt(n));        // 4 standard errors
  EXPECT_NEAR(m2, 1.0, 4.0 * std::sqrt(2.0 / n));  // the variance of z^2 is 2
}

}  // namespace
}  // namespace semloc
