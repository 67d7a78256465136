#include "localization/laser/mode_verifier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/angles.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"
#include "filter_test_util.h"
#include "test_util.h"

namespace semloc {
namespace {

using testing::PlainFilter;

// Two 6 x 5 m rooms side by side, each with a 0.3 m chair; the east room's stands 15 cm
// further north. A place in one room and the same place in the other score nearly alike
// in the filter's 0.2 m field.
class ModeVerifierTest : public ::testing::Test {
 protected:
  static std::string Yaml() {
    std::string y = semloc::testing::RoomScenarioYaml();
    const size_t from = y.find("world:"), to = y.find("trajectory:");
    y.replace(y.find("[[1, 1], [9, 1], [9, 7], [1, 7]]"), 32, "[[1, 1], [5, 1], [5, 4], [1, 4]]");
    return y.replace(from, to - from, R"(world:
  walls:
    - {points: [[0, 0], [12, 0], [12, 5], [0, 5], [0, 0]], height: 3.0}
    - {points: [[6, 0], [6, 5]], height: 3.0}
  objects:
    - {class: chair, x: 5.0, y: 4.2, yaw: 0.0, size: [0.3, 0.3, 0.9]}
    - {class: chair, x: 11.0, y: 4.35, yaw: 0.0, size: [0.3, 0.3, 0.9]}
)");
  }
  sim::Scenario rooms_ = sim::ParseScenario(Yaml(), "rooms.yaml");
  OccupancyGrid grid_ = RasterizeFloorPlan(rooms_.world, 0.05, 0.3);
  const sim::CollisionWorld world_{rooms_.world};

  // Seeded around (3, 2) in the west room with weight `west` and around (9, 2) in the
  // east room with the rest, the robot turning in place at (3, 2) for `scans` scans
  // (10 Hz, 0.5 rad/s); the estimate at the end.
  PoseEstimate Turn(LaserMcl* mcl, ModeVerifier* verifier, double west, int scans, uint64_t seed) const {
    sim::LaserSpec spec;
    spec.height_m = 0.3;
    sim::LaserModel laser(spec, seed);
    mcl->InitializeAround({PoseHypothesis{3.0, 2.0, 0.2, west}, PoseHypothesis{9.0, 2.0, 0.2, 1 - west}}, 0.3, 0.1);
    OdomSample previous{0, 0, 0, 0.2};
    for (int k = 0; k < scans; ++k) {
      const OdomSample now{k * 0.1, 0, 0, 0.2 + 0.05 * k};
      if (k > 0) mcl->PredictOdometry(previous, now);
      previous = now;
      const LaserScan scan = laser.Scan(world_, {3.0, 2.0, 0.2 + 0.05 * k}, k * 0.1);
      EXPECT_TRUE(mcl->Update(scan));
      mcl->ResampleIfNeeded();
      if (verifier) verifier->Observe(scan, now, mcl);
    }
    return mcl->Estimate();
  }
};

TEST_F(ModeVerifierTest, ModesAreTheCloudsClustersHeaviestFirst) {
  FilterOptions o = PlainFilter(5000);
  LaserMcl mcl(grid_, o, {});
  mcl.InitializeAround({PoseHypothesis{3.0, 2.0, 0.5, 0.4}, PoseHypothesis{9.0, 3.0, -1.0, 0.6}}, 0.2, 0.05);
  const std::vector<PoseHypothesis> modes = mcl.Modes(0.05);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_NEAR(modes[0].x, 9.0, 0.05);
  EXPECT_NEAR(modes[0].y, 3.0, 0.05);
  EXPECT_NEAR(modes[0].theta, -1.0, 0.02);
  EXPECT_NEAR(modes[0].weight, 0.6, 0.03);
  EXPECT_NEAR(modes[1].x, 3.0, 0.05);
  EXPECT_NEAR(modes[1].weight, 0.4, 0.03);
  EXPECT_TRUE(mcl.Modes(0.5).size() == 1);
}

TEST_F(ModeVerifierTest, TheEstimateIsTheHeaviestModeNotTheModeOfTheHeaviestParticles) {
  // 6 % of the particles within 5 mm of the truth in the west room, 94 % spread 0.25 m
  // about the look-alike place in the east room. After one scan from the truth the 8
  // heaviest particles are all west, but the east mode holds most of the weight: the
  // estimate, the strongest mode, is east.
  FilterOptions o = PlainFilter(1000);
  LaserMcl mcl(grid_, o, {});
  mcl.InitializeAround(9.0, 2.0, 0.2, 0.25, 0.08);
  mcl.InitializeAround(3.0, 2.0, 0.2, 0.005, 0.002, 0.06);
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  sim::LaserModel laser(spec, 5);
  ASSERT_TRUE(mcl.Update(laser.Scan(world_, {3.0, 2.0, 0.2}, 0.0)));
  double east = 0;
  int west_in_top8 = 0;
  std::vector<int> order(mcl.size());
  for (int i = 0; i < mcl.size(); ++i) order[i] = i, east += mcl.x()[i] > 6 ? mcl.weights()[i] : 0;
  std::partial_sort(order.begin(), order.begin() + 8, order.end(),
                    [&](int a, int b) { return mcl.weights()[a] > mcl.weights()[b]; });
  for (int k = 0; k < 8; ++k) west_in_top8 += mcl.x()[order[k]] < 6;
  std::printf("east mass %.3f, west particles among the 8 heaviest: %d\n", east, west_in_top8);
  ASSERT_GT(east, 0.6);
  ASSERT_EQ(west_in_top8, 8);
  const PoseEstimate e = mcl.Estimate();
  EXPECT_NEAR(e.x, 9.0, 0.1);
  EXPECT_NEAR(e.y, 2.0, 0.1);
  const std::vector<PoseHypothesis> modes = mcl.Modes(0.05);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_NEAR(modes[0].weight, east, 0.05);
}

TEST_F(ModeVerifierTest, TheRoomsDifferLittleInTheBroadFieldAndClearlyInTheSharpOne) {
  // Log-likelihood of 12 s of turning at the truth in the west room minus at the same
  // place in the east room, summed: the 0.2 m field cannot tell them apart at 99 %, the
  // 0.05 m field by far.
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  sim::LaserModel laser(spec, 3);
  LaserMclOptions o;
  const LaserMcl broad(grid_, PlainFilter(2000), o);
  o.field.sigma_hit_m = 0.05;
  const LaserMcl sharp(grid_, PlainFilter(2000), o);
  double broad_lead = 0, sharp_lead = 0;
  for (int k = 0; k < 120; ++k) {
    const double th = 0.2 + 0.05 * k;
    const LaserScan scan = laser.Scan(world_, {3.0, 2.0, th}, k * 0.1);
    broad_lead += broad.ScanLogLikelihood(scan, 3, 2, th) - broad.ScanLogLikelihood(scan, 9, 2, th);
    sharp_lead += sharp.ScanLogLikelihood(scan, 3, 2, th) - sharp.ScanLogLikelihood(scan, 9, 2, th);
  }
  std::printf("the west room's lead: broad field %.2f nats, sharp field %.2f nats\n", broad_lead, sharp_lead);
  EXPECT_GT(broad_lead, 0);
  EXPECT_LT(broad_lead, std::log(99.0));  // short of a 99 % decision
  EXPECT_GT(sharp_lead, 10 * broad_lead);
}

TEST_F(ModeVerifierTest, TheSharpFieldPicksTheRoomWhoseChairFits) {
  // A broad-field cloud seeded 10 % in the right room and 90 % in the look-alike settles
  // in either, as the prior and resampling noise decide; with the verifier it ends in the
  // right one, its hypothesis refined onto the truth.
  int right[2] = {0, 0};  // without, with the verifier
  for (int with = 0; with < 2; ++with) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      FilterOptions o = PlainFilter(500);
      o.seed = seed;
      LaserMcl mcl(grid_, o, {});
      ModeVerifierOptions vo;
      vo.enabled = true;
      ModeVerifier verifier(mcl, vo);
      const PoseEstimate e = Turn(&mcl, with ? &verifier : nullptr, 0.1, 120, seed);
      right[with] += std::hypot(e.x - 3.0, e.y - 2.0) < 0.2;
      if (!with) continue;
      int near_truth = 0;
      for (const ModeVerifier::Hypothesis& h : verifier.hypotheses()) {
        if (std::hypot(h.pose.x - 3.0, h.pose.y - 2.0) > 0.05) continue;
        EXPECT_NEAR(AngleDiff(h.pose.theta, 0.2 + 0.05 * 119), 0.0, 0.02);
        ++near_truth;
      }
      EXPECT_EQ(near_truth, 1) << seed;
    }
  }
  std::printf("right room: filter alone %d/20, with the verifier %d/20\n", right[0], right[1]);
  EXPECT_EQ(right[1], 20);
  EXPECT_LE(right[0], 17);
}

TEST_F(ModeVerifierTest, AScanWithoutBeamsOnlyCarriesTheHypothesesAndResetForgetsThem) {
  FilterOptions o = PlainFilter(500);
  LaserMcl mcl(grid_, o, {});
  ModeVerifierOptions vo;
  vo.enabled = true;
  vo.window_scans = 2;  // so that a scan carried by the wrong odometry would show
  ModeVerifier verifier(mcl, vo);
  Turn(&mcl, &verifier, 0.5, 30, 4);
  const std::vector<ModeVerifier::Hypothesis> before = verifier.hypotheses();
  ASSERT_FALSE(before.empty());
  // A scan of NaN ranges, 0.1 rad of turning later: no score, the poses turned by 0.1.
  sim::LaserSpec spec;
  spec.height_m = 0.3;
  LaserScan blind = sim::LaserModel(spec, 4).Scan(world_, {3.0, 2.0, 0.0}, 3.0);
  blind.ranges.assign(blind.ranges.size(), NAN);
  EXPECT_FALSE(verifier.Observe(blind, {3.0, 0, 0, 0.2 + 0.05 * 29 + 0.1}, &mcl));
  ASSERT_EQ(verifier.hypotheses().size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    const ModeVerifier::Hypothesis& h = verifier.hypotheses()[i];
    EXPECT_EQ(h.scores.size(), before[i].scores.size());
    EXPECT_NEAR(h.pose.x, before[i].pose.x, 1e-12);
    EXPECT_NEAR(AngleDiff(h.pose.theta, before[i].pose.theta), 0.1, 1e-9);
  }
  // The next scan, 0.05 rad later, refines each against the scans before the blind one
  // at their own odometry: the west hypothesis stays on the truth.
  const double th = 0.2 + 0.05 * 29 + 0.15;
  verifier.Observe(sim::LaserModel(spec, 5).Scan(world_, {3.0, 2.0, th}, 3.1), {3.1, 0, 0, th}, &mcl);
  int on_truth = 0;
  for (const ModeVerifier::Hypothesis& h : verifier.hypotheses())
    on_truth += std::hypot(h.pose.x - 3.0, h.pose.y - 2.0) < 0.05 && std::abs(AngleDiff(h.pose.theta, th)) < 0.02;
  EXPECT_EQ(on_truth, 1);
  verifier.Reset();
  EXPECT_TRUE(verifier.hypotheses().empty());
}

}  // namespace
}  // namespace semloc
