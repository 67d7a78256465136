// The particle filter's shared parts, one at a time: systematic resampling is unbiased,
// log-weights normalise through -inf, NaN and huge values, augmented MCL injects at its
// stated rate, the estimate is the heaviest mode's mean with its covariance, options
// validate themselves, and the thread pool's blocks give the same bits for any count.
#include "localization/mcl/particle_cloud.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"

namespace semloc {
namespace {

TEST(SystematicResample, CopiesAreUnbiasedAndWithinOneOfTheExpectedCount) {
  // E[copies of i] = N w_i, and systematic resampling keeps every count within 1 of it.
  const std::vector<double> w = {0.5, 0.25, 0.125, 0.0625, 0.03125, 0.03125};
  const int n = 1000, draws = 2000;
  Rng rng(5, "test");
  std::vector<double> mean(w.size(), 0);
  std::vector<int> indices;
  for (int d = 0; d < draws; ++d) {
    SystematicResample(w, &rng, &indices, n);
    ASSERT_EQ(indices.size(), static_cast<size_t>(n));
    std::vector<int> count(w.size(), 0);
    for (int i : indices) ++count[i];
    for (size_t i = 0; i < w.size(); ++i) {
      EXPECT_LE(std::abs(count[i] - n * w[i]), 1.0 + 1e-9) << "draw " << d << " particle " << i;
      mean[i] += count[i] / static_cast<double>(draws);
    }
  }
  // The fractional part of N w_i is drawn: its mean converges at 1 / sqrt(draws).
  for (size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(mean[i], n * w[i], 0.05) << i;
}

TEST(SystematicResample, FractionalExpectationsAreMetOnAverage) {
  // w = 1/3 each, n = 4: every count is 1 or 2 and averages 4/3.
  const std::vector<double> w = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  Rng rng(6, "test");
  std::vector<double> mean(3, 0);
  std::vector<int> indices;
  const int draws = 30000;
  for (int d = 0; d < draws; ++d) {
    SystematicResample(w, &rng, &indices, 4);
    std::vector<int> count(3, 0);
    for (int i : indices) ++count[i];
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(count[i] == 1 || count[i] == 2) << count[i];
      mean[i] += count[i] / static_cast<double>(draws);
    }
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mean[i], 4.0 / 3, 0.02) << i;  // sd of the mean ~0.003
}

TEST(NormalizeFromLog, HandlesMinusInfinityHugeValuesAndTheDegenerateCase) {
  std::vector<double> w;
  // Log-weights whose exp overflows (> 709.78): shifted by the maximum, so no overflow.
  ASSERT_TRUE(NormalizeFromLog({800, 800 - std::log(3.0), -INFINITY}, &w));
  EXPECT_NEAR(w[0], 0.75, 1e-12);
  EXPECT_NEAR(w[1], 0.25, 1e-12);
  EXPECT_EQ(w[2], 0.0);
  // Whose exp underflows (< -745): the same ratios (to the rounding of -1e4 + log 4).
  ASSERT_TRUE(NormalizeFromLog({-1e4, -1e4 + std::log(4.0)}, &w));
  EXPECT_NEAR(w[0], 0.2, 1e-10);
  EXPECT_NEAR(w[1], 0.8, 1e-10);
  // Every weight -inf, or NaN: uniform, and reported.
  EXPECT_FALSE(NormalizeFromLog({-INFINITY, -INFINITY, -INFINITY, -INFINITY}, &w));
  for (double v : w) EXPECT_EQ(v, 0.25);
  EXPECT_FALSE(NormalizeFromLog({NAN, NAN}, &w));
  for (double v : w) EXPECT_EQ(v, 0.5);
  // +inf is not a weight either.
  EXPECT_FALSE(NormalizeFromLog({INFINITY, 0.0}, &w));
  // Any thread count, the same bits.
  std::vector<double> lw(5000), w1, w2;
  Rng rng(7, "test");
  for (double& l : lw) l = rng.Normal(30);
  NormalizeFromLog(lw, &w1, 1);
  NormalizeFromLog(lw, &w2, 2);
  EXPECT_EQ(w1, w2);
  EXPECT_NEAR(std::accumulate(w1.begin(), w1.end(), 0.0), 1.0, 1e-12);
}

TEST(AugmentedMcl, InjectsOneMinusFastOverSlowAndNothingWhenDisabled) {
  AugmentedMcl a(0.1, 0.5);
  a.Observe(1.0);  // both start at the first value
  EXPECT_EQ(a.InjectionProbability(), 0.0);
  a.Observe(0.2);  // w_slow = 0.92, w_fast = 0.6
  EXPECT_NEAR(a.InjectionProbability(), 1 - 0.6 / 0.92, 1e-12);
  a.Reset();
  EXPECT_EQ(a.InjectionProbability(), 0.0);
  AugmentedMcl off(0.1, 0.0);
  off.Observe(1.0);
  off.Observe(1e-9);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.InjectionProbability(), 0.0);
}

// A cloud of n particles in two modes: share `first` at (0, 0, 0.5), the rest at
// (10, 0, -1), each spread by sigma.
ParticleCloud TwoModes(int n, double first, double sigma, const FilterOptions& base = {}) {
  FilterOptions o = base;
  o.particles = n;
  ParticleCloud cloud(o, false, "test");
  Rng rng(11, "modes");
  const int split = static_cast<int>(first * n);
  cloud.Initialize([&](int i) {
    const bool a = i < split;
    cloud.x[i] = (a ? 0.0 : 10.0) + rng.Normal(sigma);
    cloud.y[i] = rng.Normal(sigma);
    cloud.theta[i] = WrapAngle((a ? 0.5 : -1.0) + rng.Normal(0.05));
  });
  return cloud;
}

constexpr ModeEstimator kEstimators[] = {ModeEstimator::kNeighbourhood, ModeEstimator::kClusters};

TEST(ParticleCloud, InjectionReplacesTheStatedShareOfParticles) {
  FilterOptions o;
  o.particles = 20000;
  o.alpha_slow = 0.1, o.alpha_fast = 0.5;
  o.resample_ess_fraction = 2;  // resample at every call
  ParticleCloud cloud(o, false, "inject");
  cloud.Initialize([&](int i) { cloud.x[i] = cloud.y[i] = cloud.theta[i] = 0; });
  const std::vector<double> zero(o.particles, 0.0);
  cloud.MultiplyWeights(zero, 1.0);
  cloud.MultiplyWeights(zero, 0.2);  // the likelihood collapsed: inject 1 - 0.6 / 0.92
  const double p = cloud.InjectionProbability();
  ASSERT_NEAR(p, 1 - 0.6 / 0.92, 1e-12);
  int injected = 0;
  ASSERT_TRUE(cloud.ResampleIfNeeded([&](int i) {
    cloud.x[i] = 100;
    ++injected;
  }));
  // Binomial(20000, 0.348): sd 67; 5 sd.
  EXPECT_NEAR(injected, p * o.particles, 340);
  EXPECT_EQ(std::count(cloud.x.begin(), cloud.x.end(), 100.0), injected);
  for (double w : cloud.w) EXPECT_EQ(w, 1.0 / o.particles);
  // Re-initialising resets augmented MCL: nothing is injected after it.
  cloud.Initialize([&](int i) { cloud.x[i] = 0; });
  EXPECT_EQ(cloud.InjectionProbability(), 0.0);
}

TEST(ParticleCloud, EachMeasurementKindHasItsOwnAugmentedMclAveragesAndTheLargestInjects) {
  // Two sensors whose mean likelihoods differ by a factor 100 (bearings against a uniform
  // bearing, laser beams per metre) interleaved: kept apart, neither looks like a collapse.
  FilterOptions o;
  o.particles = 100;
  o.alpha_slow = 0.1, o.alpha_fast = 0.5;
  ParticleCloud cloud(o, false, "channels");
  cloud.Initialize([&](int i) { cloud.x[i] = cloud.y[i] = cloud.theta[i] = 0; });
  const std::vector<double> zero(o.particles, 0.0);
  for (int k = 0; k < 10; ++k) {
    cloud.MultiplyWeights(zero, 1.0, 0);
    cloud.SetLogWeights(zero, 0.01, 1);
  }
  EXPECT_EQ(cloud.InjectionProbability(), 0.0);
  // In one channel they would: 1 - w_fast / w_slow after the same sequence.
  AugmentedMcl mixed(0.1, 0.5);
  for (int k = 0; k < 10; ++k) mixed.Observe(1.0), mixed.Observe(0.01);
  EXPECT_GT(mixed.InjectionProbability(), 0.3);
  // One channel collapsing is enough: the largest probability of the two.
  cloud.SetLogWeights(zero, 0.002, 1);
  AugmentedMcl laser(0.1, 0.5);
  for (int k = 0; k < 10; ++k) laser.Observe(0.01);
  laser.Observe(0.002);
  EXPECT_NEAR(cloud.InjectionProbability(), laser.InjectionProbability(), 1e-15);
  EXPECT_GT(cloud.InjectionProbability(), 0.2);
  EXPECT_THROW(cloud.MultiplyWeights(zero, 1.0, ParticleCloud::kChannels), std::invalid_argument);
  EXPECT_THROW(cloud.SetLogWeights(zero, 1.0, -1), std::invalid_argument);
}

TEST(ParticleCloud, InjectedStatesJoinTheEstimateOnceAMeasurementWeighsThem) {
  // A cloud at the origin whose likelihood collapses: augmented MCL replaces 88 % of it
  // with states at x = 100. Until a measurement weighs them they are not the posterior:
  // the estimate stays at the origin, localized, with the kept particles' whole mass.
  for (const ModeEstimator estimator : kEstimators) {
  SCOPED_TRACE(estimator == ModeEstimator::kClusters ? "clusters" : "neighbourhood");
  FilterOptions o;
  o.estimator = estimator;
  o.particles = 10000;
  o.alpha_slow = 0.1, o.alpha_fast = 0.9;
  o.resample_ess_fraction = 2;  // resample at every call
  ParticleCloud cloud(o, false, "inject");
  cloud.Initialize([&](int i) { cloud.x[i] = cloud.y[i] = cloud.theta[i] = 0; });
  const std::vector<double> zero(o.particles, 0.0);
  cloud.MultiplyWeights(zero, 1.0);
  cloud.MultiplyWeights(zero, 0.01);  // w_slow 0.901, w_fast 0.109
  ASSERT_NEAR(cloud.InjectionProbability(), 1 - 0.109 / 0.901, 1e-12);
  ASSERT_TRUE(cloud.ResampleIfNeeded([&](int i) { cloud.x[i] = 100; }));
  const double injected = std::count(cloud.x.begin(), cloud.x.end(), 100.0) / static_cast<double>(o.particles);
  ASSERT_NEAR(injected, 0.879, 0.02);
  PoseEstimate e = cloud.Estimate();
  EXPECT_EQ(e.x, 0.0);
  EXPECT_NEAR(e.mode_mass, 1.0, 1e-9);
  EXPECT_TRUE(e.localized);
  EXPECT_EQ(e.position_spread_m, 0.0);  // of the weighed particles
  EXPECT_EQ(cloud.EstimateNear(e).x, 0.0);
  // A measurement that finds both places equally likely weighs them all: the injected
  // states are now the heavier mode.
  cloud.MultiplyWeights(zero, 1.0);
  e = cloud.Estimate();
  EXPECT_NEAR(e.x, 100.0, 1e-9);
  EXPECT_NEAR(e.mode_mass, injected, 1e-9);
  }
}

TEST(ParticleCloud, InjectOnlyWhenLostSparesALocalizedCloud) {
  // The likelihood collapses (augmented MCL would replace 88 % of the particles): with
  // inject_only_when_lost a localized cloud keeps every particle, a spread one does not.
  for (const bool spread : {false, true}) {
    FilterOptions o;
    o.particles = 2000;
    o.alpha_slow = 0.1, o.alpha_fast = 0.9;
    o.resample_ess_fraction = 2;
    o.inject_only_when_lost = true;
    ParticleCloud cloud(o, false, "lost");
    Rng rng(3, "lost");
    cloud.Initialize([&](int i) {
      cloud.x[i] = spread ? rng.Uniform(0.0, 20.0) : rng.Normal(0.1);
      cloud.y[i] = spread ? rng.Uniform(0.0, 20.0) : rng.Normal(0.1);
      cloud.theta[i] = 0;
    });
    const std::vector<double> zero(o.particles, 0.0);
    cloud.MultiplyWeights(zero, 1.0);
    cloud.MultiplyWeights(zero, 0.01);
    ASSERT_GT(cloud.InjectionProbability(), 0.8);
    ASSERT_EQ(cloud.Estimate().localized, !spread);
    int injected = 0;
    cloud.ResampleIfNeeded([&](int i) {
      cloud.x[i] = 100;
      ++injected;
    });
    if (spread) EXPECT_GT(injected, 1500);
    else EXPECT_EQ(injected, 0);
  }
}

TEST(ParticleCloud, LocalizedWhenTheModeHoldsLocalizedMass) {
  for (const ModeEstimator estimator : kEstimators) {
  SCOPED_TRACE(estimator == ModeEstimator::kClusters ? "clusters" : "neighbourhood");
  FilterOptions o;
  o.estimator = estimator;
  EXPECT_TRUE(TwoModes(10000, 0.3, 0.1, o).Estimate().localized);  // 70 %
  EXPECT_TRUE(TwoModes(10000, 0.45, 0.1, o).Estimate().localized);  // 55 %
  o.localized_mass = 0.75;
  EXPECT_FALSE(TwoModes(10000, 0.3, 0.1, o).Estimate().localized);
  // A cloud spread evenly over 20 m x 20 m: no 1 m neighbourhood holds half of it, and
  // AMCL's clusters join its touching cells into one cluster as wide as the cloud.
  o.localized_mass = 0.5;
  o.particles = 10000;
  ParticleCloud spread(o, false, "spread");
  Rng rng(2, "spread");
  spread.Initialize([&](int i) {
    spread.x[i] = rng.Uniform(0.0, 20.0), spread.y[i] = rng.Uniform(0.0, 20.0), spread.theta[i] = rng.Uniform(-kPi, kPi);
  });
  const PoseEstimate e = spread.Estimate();
  EXPECT_FALSE(e.localized);
  if (estimator == ModeEstimator::kNeighbourhood) EXPECT_LT(e.mode_mass, 0.05);
  else EXPECT_GT(std::sqrt(e.covariance(0, 0) + e.covariance(1, 1)), 5.0);
  }
}

TEST(ParticleCloud, ResamplesOnlyBelowTheEssThreshold) {
  FilterOptions o;
  o.particles = 100;
  o.resample_ess_fraction = 0.5;
  ParticleCloud cloud(o, true, "ess");
  cloud.Initialize([&](int i) { cloud.x[i] = i, cloud.vx[i] = -i; });
  const auto never = [](int) { FAIL() << "no injection without augmented MCL's drop"; };
  EXPECT_FALSE(cloud.ResampleIfNeeded(never));  // uniform: ESS = N
  std::vector<double> ll(100, 0.0);
  for (int i = 0; i < 30; ++i) ll[i] = -INFINITY;  // ESS = 70 >= 50
  cloud.MultiplyWeights(ll, 1.0);
  EXPECT_NEAR(cloud.EffectiveSampleSize(), 70, 1e-9);
  EXPECT_FALSE(cloud.ResampleIfNeeded(never));
  for (int i = 30; i < 80; ++i) ll[i] = -INFINITY;  // ESS = 20 < 50
  cloud.MultiplyWeights(ll, 1.0);
  EXPECT_TRUE(cloud.ResampleIfNeeded(never));
  // Only the 20 surviving particles remain, each state with its own velocity.
  for (int i = 0; i < cloud.size(); ++i) {
    EXPECT_GE(cloud.x[i], 80);
    EXPECT_EQ(cloud.vx[i], -cloud.x[i]);
  }
}

// A filter's own per-particle state (AddBlock) travels with its particle through
// resampling, to a larger or smaller cloud, and a resize keeps the rows it keeps.
TEST(ParticleCloud, ABlockTravelsWithItsParticle) {
  FilterOptions o;
  o.particles = 50;
  ParticleCloud cloud(o, false, "block");
  EXPECT_THROW(cloud.AddBlock(0), std::invalid_argument);
  const int b = cloud.AddBlock(3);
  cloud.Initialize([&](int i) {
    cloud.x[i] = i;
    double* row = cloud.block(b, i);
    row[0] = i, row[1] = 2.0 * i, row[2] = -i;
  });
  std::vector<double> ll(50, -INFINITY);
  for (const int i : {3, 17, 41}) ll[i] = 0;
  cloud.MultiplyWeights(ll, 1.0);
  for (const int n : {80, 20}) {
    cloud.ResampleTo(n);
    ASSERT_EQ(cloud.size(), n);
    for (int i = 0; i < n; ++i) {
      const double* row = cloud.block(b, i);
      EXPECT_TRUE(cloud.x[i] == 3 || cloud.x[i] == 17 || cloud.x[i] == 41) << cloud.x[i];
      EXPECT_EQ(row[0], cloud.x[i]);
      EXPECT_EQ(row[1], 2 * cloud.x[i]);
      EXPECT_EQ(row[2], -cloud.x[i]);
    }
  }
  const double kept = cloud.x[5];
  cloud.Resize(60);
  EXPECT_EQ(cloud.block(b, 5)[1], 2 * kept);
}

TEST(ParticleCloud, SetLogWeightsIsMultiplyWeightsInLogSpace) {
  FilterOptions o;
  o.particles = 1000;
  ParticleCloud a(o, false, "a"), b(o, false, "a");
  Rng rng(3, "ll");
  std::vector<double> ll(o.particles), prior(o.particles);
  for (double& l : ll) l = rng.Normal(5);
  for (double& p : prior) p = rng.Uniform(0.1, 1.0);
  const std::vector<double> zero(o.particles, 0.0);
  for (ParticleCloud* c : {&a, &b}) {  // the same non-uniform prior weights in both
    c->w = prior;
    c->MultiplyWeights(zero, 1.0);
  }
  a.MultiplyWeights(ll, 1.0);
  std::vector<double> log_w(o.particles);
  for (int i = 0; i < o.particles; ++i) log_w[i] = std::log(b.w[i]) + ll[i];
  b.SetLogWeights(log_w, 1.0);
  for (int i = 0; i < o.particles; ++i) EXPECT_NEAR(a.w[i], b.w[i], 1e-12 * (1 + a.w[i]));
}

TEST(ParticleCloud, EstimateIsTheHeavierModesMeanAndCovariance) {
  // 70 % of the particles at (10, 0, -1): the weighted mean of all (at x = 7) is in
  // neither mode; the estimate is the heavy mode's mean, for either kind of mode.
  for (const ModeEstimator estimator : kEstimators) {
  SCOPED_TRACE(estimator == ModeEstimator::kClusters ? "clusters" : "neighbourhood");
  FilterOptions o;
  o.estimator = estimator;
  const double sigma = 0.1;
  const ParticleCloud cloud = TwoModes(20000, 0.3, sigma, o);
  const PoseEstimate e = cloud.Estimate();
  EXPECT_NEAR(e.x, 10.0, 0.01);
  EXPECT_NEAR(e.y, 0.0, 0.01);
  EXPECT_NEAR(e.theta, -1.0, 0.01);
  EXPECT_NEAR(e.mode_mass, 0.7, 1e-9);  // the share of the weight it stands for
  EXPECT_TRUE(e.localized);             // a majority
  // Its covariance: sigma^2 on x and y, 0.05^2 on theta, uncorrelated (3 sd of the
  // sample variances at 14 000 particles: 3.6 %).
  EXPECT_NEAR(e.covariance(0, 0), sigma * sigma, 0.04 * sigma * sigma);
  EXPECT_NEAR(e.covariance(1, 1), sigma * sigma, 0.04 * sigma * sigma);
  EXPECT_NEAR(e.covariance(2, 2), 0.05 * 0.05, 0.04 * 0.05 * 0.05);
  EXPECT_NEAR(e.covariance(0, 1), 0.0, 0.05 * sigma * sigma);
  EXPECT_EQ(e.covariance, e.covariance.transpose());  // exactly symmetric
  // The spread is still the whole cloud's: sqrt(0.3 * 0.7) * 10 m between the modes.
  EXPECT_NEAR(e.position_spread_m, std::sqrt(0.21 * 100 + 2 * sigma * sigma), 0.05);
  // Modes: both, heaviest first, with their masses.
  const std::vector<PoseHypothesis> modes = cloud.Modes(0.05);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_NEAR(modes[0].x, 10.0, 0.01);
  EXPECT_NEAR(modes[0].weight, 0.7, 1e-9);
  EXPECT_NEAR(modes[1].x, 0.0, 0.01);
  EXPECT_NEAR(modes[1].theta, 0.5, 0.01);
  EXPECT_NEAR(modes[1].weight, 0.3, 1e-9);
  // The particles of the reported mode: the heavy one's.
  EXPECT_EQ(cloud.HeaviestMode().size(), 14000u);
  }
}

TEST(ParticleCloud, ACloudStretchedAlongACorridorIsOneClusterWhoseMeanMissesThePeak) {
  // 60 % of the particles within 0.1 m of (0, 0), 40 % spread evenly along 20 m of
  // corridor (x in [0, 20]): the neighbourhood estimate is the peak; AMCL's clusters
  // chain the corridor's cells into one cluster whose mean is 4 m down the corridor.
  FilterOptions o;
  o.particles = 20000;
  auto estimate = [&](ModeEstimator estimator) {
    o.estimator = estimator;
    ParticleCloud cloud(o, false, "corridor");
    Rng rng(5, "corridor");
    cloud.Initialize([&](int i) {
      const bool peak = i < 12000;
      cloud.x[i] = peak ? rng.Normal(0.1) : rng.Uniform(0.0, 20.0);
      cloud.y[i] = rng.Normal(0.1);
      cloud.theta[i] = rng.Normal(0.05);
    });
    return cloud.Estimate();
  };
  EXPECT_NEAR(estimate(ModeEstimator::kNeighbourhood).x, 0.0, 0.05);
  EXPECT_NEAR(estimate(ModeEstimator::kClusters).x, 0.4 * 10.0, 0.2);
}

TEST(ParticleCloud, ClustersAreTouchingCellsWithThetaAroundTheCircle) {
  // Point groups (no spread) of equal weight: cells of 0.5 m x 0.5 m x 10 degrees touch
  // when their keys differ by at most 1 in each dimension.
  auto modes_of = [](const std::vector<std::array<double, 3>>& poses) {
    FilterOptions o;
    o.estimator = ModeEstimator::kClusters;
    o.particles = static_cast<int>(poses.size());
    ParticleCloud cloud(o, false, "clusters");
    cloud.Initialize([&](int i) { cloud.x[i] = poses[i][0], cloud.y[i] = poses[i][1], cloud.theta[i] = poses[i][2]; });
    return cloud.Modes(0.0);
  };
  // Cells 0 and 1 in x touch; cells 0 and 3 do not.
  EXPECT_EQ(modes_of({{0.1, 0.1, 0}, {0.6, 0.1, 0}}).size(), 1u);
  EXPECT_EQ(modes_of({{0.1, 0.1, 0}, {1.6, 0.1, 0}}).size(), 2u);
  // A chain of touching cells is one cluster, whatever its length.
  EXPECT_EQ(modes_of({{0.1, 0.1, 0}, {0.6, 0.1, 0}, {1.1, 0.1, 0}, {1.6, 0.1, 0}}).size(), 1u);
  // Headings 20 degrees apart are two cells apart: two clusters at one place.
  EXPECT_EQ(modes_of({{0.1, 0.1, 0.01}, {0.1, 0.1, 0.01 + 25 * kPi / 180}}).size(), 2u);
  // Headings either side of +-pi are neighbours; the mean heading is pi, not 0.
  const std::vector<PoseHypothesis> seam = modes_of({{0.1, 0.1, kPi - 0.01}, {0.1, 0.1, -kPi + 0.01}});
  ASSERT_EQ(seam.size(), 1u);
  EXPECT_NEAR(std::abs(seam[0].theta), kPi, 1e-9);
  EXPECT_NEAR(seam[0].weight, 1.0, 1e-12);
  // Far away or non-finite states do not overflow a key.
  EXPECT_EQ(modes_of({{1e300, 0, 0}, {-1e300, 0, 0}, {0, 0, 0}}).size(), 3u);
}

TEST(ParticleCloud, HysteresisKeepsTheReportedModeUntilAnotherIsClearlyHeavier) {
  for (const ModeEstimator estimator : kEstimators) {
  SCOPED_TRACE(estimator == ModeEstimator::kClusters ? "clusters" : "neighbourhood");
  FilterOptions o;
  o.estimator = estimator;
  o.mode_switch_ratio = 3;
  // 45 / 55: the reported mode at x = 0 stays; without a previous pose the heavier wins.
  const ParticleCloud close = TwoModes(10000, 0.45, 0.1, o);
  PoseEstimate previous;
  EXPECT_NEAR(close.EstimateNear(previous).x, 0.0, 0.02);
  EXPECT_NEAR(close.EstimateNear(previous).mode_mass, 0.45, 1e-9);
  EXPECT_NEAR(close.Estimate().x, 10.0, 0.02);
  // 20 / 80: more than 3 times heavier, so the estimate moves.
  const ParticleCloud clear = TwoModes(10000, 0.2, 0.1, o);
  EXPECT_NEAR(clear.EstimateNear(previous).x, 10.0, 0.02);
  // Ratio 1 (the default): always the heaviest.
  o.mode_switch_ratio = 1;
  const ParticleCloud plain = TwoModes(10000, 0.45, 0.1, o);
  EXPECT_NEAR(plain.EstimateNear(previous).x, 10.0, 0.02);
  }
}

TEST(Kld, FoxsBoundByHand) {
  // (k - 1) / (2 eps) (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3, eps 0.01, z 0.99
  // (AMCL's defaults), worked out by hand: k = 2: 50 * 1.24446^3 = 96.37 -> 97.
  EXPECT_EQ(KldParticles(1, 0.01, 0.99), 0);
  EXPECT_EQ(KldParticles(2, 0.01, 0.99), 97);
  EXPECT_EQ(KldParticles(10, 0.01, 0.99), 651);
  EXPECT_EQ(KldParticles(100, 0.01, 0.99), 5644);
  EXPECT_EQ(KldParticles(1000, 0.01, 0.99), 52162);
  EXPECT_LT(KldParticles(100, 0.05, 0.99), KldParticles(100, 0.01, 0.99));  // a looser bound needs fewer
}

TEST(Kld, AConvergedCloudShrinksToTheMinimumAndASpreadOneKeepsTheMaximum) {
  FilterOptions o;
  o.particles = 20000;
  o.kld = true;
  o.kld_min_particles = 300;
  o.resample_ess_fraction = 2;  // resample at every call
  o.alpha_fast = 0;
  const auto never = [](int) { FAIL() << "no injection"; };
  // Every particle within 2 cm and 1 degree: one or a few cells -> the minimum.
  ParticleCloud tight(o, false, "kld");
  Rng rng(2, "kld");
  tight.Initialize([&](int i) { tight.x[i] = 0.25 + rng.Normal(0.02), tight.y[i] = 0.25 + rng.Normal(0.02), tight.theta[i] = rng.Normal(0.01); });
  EXPECT_EQ(tight.KldSize(), 300);
  ASSERT_TRUE(tight.ResampleIfNeeded(never));
  EXPECT_EQ(tight.size(), 300);
  // Uniform over 50 m x 50 m and every heading: thousands of cells -> the maximum.
  ParticleCloud wide(o, false, "kld");
  wide.Initialize([&](int i) { wide.x[i] = rng.Uniform(0, 50), wide.y[i] = rng.Uniform(0, 50), wide.theta[i] = rng.Uniform(-kPi, kPi); });
  EXPECT_EQ(wide.KldSize(), 20000);
  // In between: a 2 m x 2 m square, headings within 30 degrees, is 4 x 4 x 3 cells (plus
  // their edges): Fox's bound for that many.
  ParticleCloud mid(o, false, "kld");
  mid.Initialize([&](int i) { mid.x[i] = rng.Uniform(0, 2), mid.y[i] = rng.Uniform(0, 2), mid.theta[i] = rng.Uniform(0.01, 0.5); });
  const int n = mid.KldSize();
  EXPECT_GE(n, KldParticles(4 * 4 * 3, 0.01, 0.99));
  EXPECT_LE(n, KldParticles(5 * 5 * 4, 0.01, 0.99));
  // Sizing draws nothing from the cloud's random stream: with kld off, the same resample.
  FilterOptions off = o;
  off.kld = false;
  ParticleCloud a(o, false, "same"), b(off, false, "same");
  for (ParticleCloud* c : {&a, &b}) c->Initialize([&, c](int i) { c->x[i] = i % 7, c->y[i] = 0, c->theta[i] = 0; });
  a.KldSize();
  a.ResampleTo(500), b.ResampleTo(500);
  EXPECT_EQ(a.x, b.x);
}

TEST(FilterOptions, IsValidNamesTheViolatedConstraint) {
  std::string error;
  EXPECT_TRUE(FilterOptions{}.IsValid(&error));
  auto error_of = [](FilterOptions o) {
    std::string e;
    EXPECT_FALSE(o.IsValid(&e));
    return e;
  };
  FilterOptions o;
  o.particles = 0;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.particles >= 1");
  o = {};
  o.alpha_slow = 0.2, o.alpha_fast = 0.1;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.alpha_fast > alpha_slow (or alpha_fast = 0)");
  o = {};
  o.odometry.alpha3 = NAN;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.odometry.alpha1..alpha4 >= 0");
  o = {};
  o.mode_switch_ratio = 0.5;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.mode_switch_ratio >= 1");
  o = {};
  o.localized_mass = 0;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.localized_mass in (0, 1]");
  o = {};
  o.threads = 0;
  EXPECT_EQ(error_of(o), "Violated constraint: filter.threads >= 1");
  // However the struct was made, the cloud will not take it.
  EXPECT_THROW(ParticleCloud(o, false, "x"), std::invalid_argument);
}

TEST(ParallelBlocks, CoversEveryIndexOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    const int n = 10007;
    std::vector<std::atomic<int>> seen(n);
    ParallelBlocks(n, threads, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) seen[i].fetch_add(1);
    });
    for (int i = 0; i < n; ++i) ASSERT_EQ(seen[i].load(), 1) << "threads " << threads << " index " << i;
  }
  int calls = 0;
  ParallelBlocks(0, 4, [&](int begin, int end) { calls += end - begin; });
  EXPECT_EQ(calls, 0);
}

// The headings' cache: std::cos and std::sin bit for bit, an entry whose heading moved
// taken again (a NaN heading included), the same on any thread count, and carried by
// resampling with its particle.
TEST(HeadingTrig, IsCosAndSinOfTheHeadingsBitsWhateverMovedThem) {
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  const int n = 3001;
  std::vector<double> theta(n);
  Rng rng(4);
  for (double& t : theta) t = rng.Uniform(-4, 4);
  theta[5] = std::numeric_limits<double>::quiet_NaN(), theta[6] = -0.0, theta[7] = 0.0;
  auto expect_current = [&](const HeadingTrig& trig, const std::string& what) {
    ASSERT_EQ(trig.size(), n) << what;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(same(trig.c(i), std::cos(theta[i]))) << what << " particle " << i;
      ASSERT_TRUE(same(trig.s(i), std::sin(theta[i]))) << what << " particle " << i;
    }
  };
  for (int threads : {1, 2, 3}) {
    HeadingTrig trig;
    trig.TakeAll(theta, threads);
    expect_current(trig, "threads " + std::to_string(threads));
    for (int i = 0; i < n; i += 7) theta[i] = WrapAngle(theta[i] + 1e-13 * (i + 1));  // moved a little
    theta[6] = 0.0, theta[7] = -0.0;                                                   // only the sign
    trig.TakeAll(theta, threads);
    expect_current(trig, "moved, threads " + std::to_string(threads));
  }
  // Entry by entry, as a neighbourhood takes them.
  HeadingTrig lazy;
  lazy.Fit(n);
  for (int i = 0; i < n; ++i) lazy.Take(i, theta[i]);
  expect_current(lazy, "taken one by one");
  // Resampling: entry i follows particle index[i].
  std::vector<int> index(n);
  for (int i = 0; i < n; ++i) index[i] = (i * 17) % n;
  std::vector<double> resampled(n);
  for (int i = 0; i < n; ++i) resampled[i] = theta[index[i]];
  lazy.Gather(index);
  theta = resampled;
  expect_current(lazy, "gathered");
}

// Probabilistic Robotics Table 5.6 written out as a serial loop of Normal() calls: the
// motion model's particles are these bits for any thread count, and its stream ends where
// this loop's does.
TEST(SampleOdometryMotion, IsTheSerialLoopBitForBitForAnyThreadCount) {
  const OdomSample a{0.0, 1.0, 2.0, 0.3}, b{0.1, 1.4, 2.1, 0.5};
  const OdometryNoise o;
  const int n = 5001;  // odd: the stream's spare is left over
  std::vector<double> x0(n), y0(n), t0(n);
  Rng init(11);
  for (int i = 0; i < n; ++i) x0[i] = init.Uniform(-5, 5), y0[i] = init.Uniform(-5, 5), t0[i] = init.Uniform(-3, 3);
  const double dx = b.x - a.x, dy = b.y - a.y, trans = std::hypot(dx, dy);
  const double rot1 = AngleDiff(std::atan2(dy, dx), a.theta), rot2 = AngleDiff(AngleDiff(b.theta, a.theta), rot1);
  const double s_r1 = std::sqrt(o.alpha1 * rot1 * rot1 + o.alpha2 * trans * trans);
  const double s_tr = std::sqrt(o.alpha3 * trans * trans + o.alpha4 * (rot1 * rot1 + rot2 * rot2));
  const double s_r2 = std::sqrt(o.alpha1 * rot2 * rot2 + o.alpha2 * trans * trans);
  Rng serial(5);
  serial.Normal();  // a spare waiting
  std::vector<double> x = x0, y = y0, t = t0;
  for (int i = 0; i < n; ++i) {
    const double r1 = rot1 - serial.Normal(s_r1), tr = trans - serial.Normal(s_tr), r2 = rot2 - serial.Normal(s_r2);
    const double th = t[i];
    x[i] += tr * std::cos(th + r1), y[i] += tr * std::sin(th + r1), t[i] = WrapAngle(th + r1 + r2);
  }
  for (int threads : {1, 2, 3}) {
    Rng rng(5);
    rng.Normal();
    std::vector<double> px = x0, py = y0, pt = t0;
    SampleOdometryMotion(a, b, o, &rng, &px, &py, &pt, threads);
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(std::memcmp(&px[i], &x[i], sizeof(double)), 0) << "threads " << threads << " particle " << i;
      ASSERT_EQ(std::memcmp(&py[i], &y[i], sizeof(double)), 0) << "threads " << threads << " particle " << i;
      ASSERT_EQ(std::memcmp(&pt[i], &t[i], sizeof(double)), 0) << "threads " << threads << " particle " << i;
    }
    Rng after = serial;
    EXPECT_EQ(rng.Normal(), after.Normal()) << "threads " << threads;
    EXPECT_EQ(rng.Bits(), after.Bits()) << "threads " << threads;
  }
}

}  // namespace
}  // namespace semloc
