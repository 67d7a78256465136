// Camera-only relocalization: the closed-form resection on known geometry, the filter's
// per-pose bearing likelihood against its update, and pose hypotheses from one frame's
// class-labelled bearings.
#include "localization/mcl/bearing_resection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>
#include <algorithm>

#include "core/angles.h"
#include "core/rng.h"

namespace semloc {
namespace {

double BearingTo(const Eigen::Vector2d& m, const Eigen::Vector3d& pose) {
  return AngleDiff(std::atan2(m.y() - pose.y(), m.x() - pose.x()), pose.z());
}

TEST(ResectBearings, RecoversThePoseFromThreeOrMoreExactBearings) {
  Rng rng(3, "resection");
  int solved = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d pose(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-kPi, kPi));
    const int k = 3 + trial % 3;
    std::vector<Eigen::Vector2d> points;
    std::vector<double> bearings;
    for (int i = 0; i < k; ++i) {
      points.emplace_back(rng.Uniform(-8, 8), rng.Uniform(-8, 8));
      bearings.push_back(BearingTo(points.back(), pose));
    }
    const auto r = ResectBearings(points, bearings);
    if (!r) continue;  // near the danger circle
    ++solved;
    EXPECT_NEAR(r->x(), pose.x(), 1e-6) << trial;
    EXPECT_NEAR(r->y(), pose.y(), 1e-6) << trial;
    EXPECT_NEAR(AngleDiff(r->z(), pose.z()), 0, 1e-6) << trial;
  }
  EXPECT_GT(solved, 480);  // random points are rarely near-degenerate
}

TEST(ResectBearings, NoPoseOnTheDangerCircleOrFromTwoBearings) {
  // The robot on the circle through the three points: every place on its arc sees the
  // same angles between them (inscribed angles), so no single pose.
  const Eigen::Vector3d pose(0, -5, 0.3);
  std::vector<Eigen::Vector2d> points;
  std::vector<double> bearings;
  for (const double a : {0.3, 1.6, 2.9}) {
    points.emplace_back(5 * std::cos(a), 5 * std::sin(a));
    bearings.push_back(BearingTo(points.back(), pose));
  }
  EXPECT_FALSE(ResectBearings(points, bearings).has_value());
  points.pop_back(), bearings.pop_back();
  EXPECT_FALSE(ResectBearings(points, bearings).has_value());
}

TEST(ResectBearings, ThePointsAreAheadAlongTheirBearings) {
  // Bearings that no pose sees all three points along (each one turned by pi): the fit's
  // heading puts some point behind, and there is no pose.
  const Eigen::Vector3d pose(1, 2, 0.5);
  const std::vector<Eigen::Vector2d> points = {{6, 2}, {1, 7}, {-4, -1}};
  std::vector<double> bearings;
  for (const auto& p : points) bearings.push_back(BearingTo(p, pose));
  ASSERT_TRUE(ResectBearings(points, bearings).has_value());
  bearings[1] = WrapAngle(bearings[1] + kPi);
  EXPECT_FALSE(ResectBearings(points, bearings).has_value());
}

// A 14 x 10 m room; classes repeat (four chairs, two doors), as in a real one.
FloorPlan Room() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {14, 0}, {14, 10}, {0, 10}, {0, 0}}, 3.0});
  const std::vector<std::tuple<const char*, double, double>> objects = {
      {"door", 0, 2}, {"door", 14, 8}, {"board", 7, 10}, {"window", 3, 0}, {"window", 11, 0},
      {"chair", 4, 4}, {"chair", 5, 6}, {"chair", 9, 4}, {"chair", 10, 6}, {"table", 7, 5}};
  for (const auto& [name, x, y] : objects) {
    MapObject o;
    o.class_name = name;
    o.x = x, o.y = y;
    p.objects.push_back(o);
  }
  return p;
}

// The bearings of the objects within the camera's range (the filter's max_range, 12 m).
std::vector<BearingObservation> Observe(const FloorPlan& map, const Eigen::Vector3d& pose) {
  std::vector<BearingObservation> z;
  for (const MapObject& o : map.objects)
    if (std::hypot(o.x - pose.x(), o.y - pose.y()) <= 12) z.push_back({o.class_name, BearingTo({o.x, o.y}, pose)});
  return z;
}

TEST(SemanticMcl, LogLikelihoodIsWhatUpdateWeighsParticlesBy) {
  const FloorPlan map = Room();
  FilterOptions f;
  f.particles = 3000;
  f.alpha_fast = 0;  // no augmented MCL: the weights are the likelihoods alone
  FloorPlan walled = map;  // with occlusion: an inner wall hides some objects from some particles
  walled.walls.push_back({{{7, 2}, {7, 8}}, 3.0});
  for (const bool occlusion : {false, true})
  for (const double detection_prob : {0.0, 0.6})
  for (const Fusion fusion : {Fusion::kProduct, Fusion::kGeometricMean})
  for (const double drift : {0.0, 0.05}) {  // drift: the first update's drifts are stationary
    SemanticMclOptions o;
    o.drift_sigma_rad = drift;
    o.fusion = fusion;
    o.smoothing_lambda = 0.5;
    o.max_range_m = 6;  // some objects out of range of some particles
    o.occlusion = occlusion;
    o.detection_prob = detection_prob;  // negative information: objects in sight not seen
    SemanticMcl mcl(occlusion ? walled : map, f, o);
    mcl.InitializeUniform();
    std::vector<BearingObservation> z = Observe(map, {4, 7, 0.3});
    z.push_back({"plant", 1.0});  // a class the map does not have
    z.erase(z.begin());  // an object not seen: with negative information, a miss where it is in sight
    std::vector<double> ll(mcl.size());
    for (int i = 0; i < mcl.size(); ++i) ll[i] = mcl.LogLikelihood(z, mcl.x()[i], mcl.y()[i], mcl.theta()[i]);
    ASSERT_TRUE(mcl.Update(z));
    const double best = *std::max_element(ll.begin(), ll.end());
    double total = 0;
    for (double& v : ll) total += v = std::exp(v - best);
    for (int i = 0; i < mcl.size(); ++i) ASSERT_NEAR(ll[i] / total, mcl.weights()[i], 1e-12 + 1e-9 * mcl.weights()[i]) << i << " occlusion " << occlusion << " detection_prob " << detection_prob << " drift " << drift << " at " << mcl.x()[i] << "," << mcl.y()[i];
  }
}

// Two rooms side by side, split by a wall at x = 6 with a doorway at y in [4, 6]; a
// plant in each (at (3, 2) and (9, 8)) and a board on the dividing wall itself.
FloorPlan TwoRooms() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {12, 0}, {12, 10}, {0, 10}, {0, 0}}, 3.0});
  p.walls.push_back({{{6, 0}, {6, 4}}, 3.0});
  p.walls.push_back({{{6, 6}, {6, 10}}, 3.0});
  for (const auto& [name, x, y] : std::vector<std::tuple<const char*, double, double>>{
           {"plant", 3, 2}, {"plant", 9, 8}, {"board", 6, 8}}) {
    MapObject o;
    o.class_name = name;
    o.x = x, o.y = y;
    p.objects.push_back(o);
  }
  return p;
}

TEST(SemanticMcl, WithOcclusionAnObjectBehindAWallIsNoCandidateAndAMissedOneInSightCosts) {
  const FloorPlan map = TwoRooms();
  FilterOptions f;
  f.particles = 10;
  SemanticMclOptions seed_model, occluding;
  occluding.occlusion = true;
  const SemanticMcl open(map, f, seed_model), walls(map, f, occluding);
  // From (3, 8) in the left room, a plant bearing toward the right room's plant
  // (through the wall at x = 6); the left room's own plant is 90 degrees away from it.
  const Eigen::Vector3d at(3, 8, 0);
  const std::vector<BearingObservation> through_wall = {{"plant", BearingTo({9, 8}, at)}};
  SemanticMclOptions short_range;
  short_range.max_range_m = 5.5;  // both plants (6 m away) out of range
  const SemanticMcl near(map, f, short_range);
  // Without occlusion the bearing matches the hidden plant exactly; with it, the plant
  // scores as an object out of range: the 90-degree error to the left room's plant.
  EXPECT_GT(open.LogLikelihood(through_wall, at.x(), at.y(), at.z()),
            walls.LogLikelihood(through_wall, at.x(), at.y(), at.z()) + 5);
  EXPECT_NEAR(walls.LogLikelihood(through_wall, at.x(), at.y(), at.z()),
              near.LogLikelihood(through_wall, at.x(), at.y(), at.z()), 1e-12);
  // Through the doorway the right room's plant is in sight: the line from (3, 3) to
  // (9, 8) crosses x = 6 at y = 5.5.
  const Eigen::Vector3d door(3, 3, 0.4);
  const std::vector<BearingObservation> via_door = {{"plant", BearingTo({9, 8}, door)}};
  EXPECT_NEAR(walls.LogLikelihood(via_door, door.x(), door.y(), door.z()),
              open.LogLikelihood(via_door, door.x(), door.y(), door.z()), 1e-12);
  // An object on the wall is seen from both sides.
  for (const Eigen::Vector3d& side : {Eigen::Vector3d(3, 8, 0.2), Eigen::Vector3d(9, 7, -1.0)}) {
    const std::vector<BearingObservation> board = {{"board", BearingTo({6, 8}, side)}};
    EXPECT_NEAR(walls.LogLikelihood(board, side.x(), side.y(), side.z()),
                open.LogLikelihood(board, side.x(), side.y(), side.z()), 1e-12);
  }
  // Objects taller than occlusion_height hide what is behind their footprint (a closed
  // door in the doorway), shorter ones do not (a table's height), and none hides itself.
  const double hidden_ll = walls.LogLikelihood(through_wall, at.x(), at.y(), at.z());  // as out of range
  for (const double height : {2.1, 0.75}) {
    FloorPlan with_door = map;
    MapObject d;
    d.class_name = "door";
    d.x = 6, d.y = 5, d.size = Eigen::Vector3d(0.05, 2.0, height);
    with_door.objects.push_back(d);
    const SemanticMcl closed(with_door, f, occluding), seed(with_door, f, seed_model);
    const double plant = closed.LogLikelihood(via_door, door.x(), door.y(), door.z());
    if (height > occluding.occlusion_height_m) {
      EXPECT_NEAR(plant, hidden_ll, 1e-12);
    } else {
      EXPECT_NEAR(plant, seed.LogLikelihood(via_door, door.x(), door.y(), door.z()), 1e-12);
    }
    const std::vector<BearingObservation> the_door = {{"door", BearingTo({6, 5}, door)}};
    EXPECT_NEAR(closed.LogLikelihood(the_door, door.x(), door.y(), door.z()),
                seed.LogLikelihood(the_door, door.x(), door.y(), door.z()), 1e-12)
        << height;
  }
  // Negative information: each object in sight that no bearing of its class points at
  // (within the gate) costs log(1 - detection_prob); a hidden one costs nothing.
  SemanticMclOptions negative = occluding;
  negative.detection_prob = 0.75;
  const SemanticMcl missing(map, f, negative);
  const double miss = std::log(0.25);
  // At (3, 8): the left plant is in sight, the right plant hidden, the board in sight.
  const std::vector<BearingObservation> board_only = {{"board", BearingTo({6, 8}, at)}};
  EXPECT_NEAR(missing.LogLikelihood(board_only, at.x(), at.y(), at.z()),
              walls.LogLikelihood(board_only, at.x(), at.y(), at.z()) + miss, 1e-12);
  const std::vector<BearingObservation> both = {{"board", BearingTo({6, 8}, at)}, {"plant", BearingTo({3, 2}, at) + 0.1}};
  EXPECT_NEAR(missing.LogLikelihood(both, at.x(), at.y(), at.z()), walls.LogLikelihood(both, at.x(), at.y(), at.z()),
              1e-12);  // 0.1 rad off: within the 0.2 rad gate
  const std::vector<BearingObservation> far_off = {{"board", BearingTo({6, 8}, at)}, {"plant", BearingTo({3, 2}, at) + 0.3}};
  EXPECT_NEAR(missing.LogLikelihood(far_off, at.x(), at.y(), at.z()),
              walls.LogLikelihood(far_off, at.x(), at.y(), at.z()) + miss, 1e-12);  // outside it: still missed
  // Through the doorway both plants are in sight: two misses.
  const std::vector<BearingObservation> board_from_door = {{"board", BearingTo({6, 8}, door)}};
  EXPECT_NEAR(missing.LogLikelihood(board_from_door, door.x(), door.y(), door.z()),
              walls.LogLikelihood(board_from_door, door.x(), door.y(), door.z()) + 2 * miss, 1e-12);
  // A cell too fine for the map: an error, not an allocation without bound.
  SemanticMclOptions fine = occluding;
  fine.occlusion_cell_m = 0.01;
  FloorPlan large = map;
  large.walls.push_back({{{0, 0}, {5000, 5000}}, 3.0});
  EXPECT_THROW(SemanticMcl(large, f, fine), std::invalid_argument);
}

TEST(BearingRelocalizer, TheStrongestHypothesisOfOneFrameIsTheTruePose) {
  const FloorPlan map = Room();
  FilterOptions f;
  f.particles = 100;
  const SemanticMcl mcl(map, f, SemanticMclOptions{});
  ResectionOptions o;
  o.enabled = true;
  const BearingRelocalizer reloc(map, mcl, o);
  Rng rng(8, "poses");
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d pose(rng.Uniform(1, 13), rng.Uniform(1, 9), rng.Uniform(-kPi, kPi));
    std::vector<BearingObservation> z = Observe(map, pose);
    for (BearingObservation& b : z) b.bearing_rad += rng.Normal(0.01);  // a little jitter
    const std::vector<PoseHypothesis> h = reloc.Hypotheses(z);
    ASSERT_FALSE(h.empty()) << trial;
    EXPECT_LT(std::hypot(h[0].x - pose.x(), h[0].y - pose.y()), 0.2) << trial;
    EXPECT_LT(std::abs(AngleDiff(h[0].theta, pose.z())), 0.05) << trial;
    double total = 0;
    for (const PoseHypothesis& m : h) total += m.weight;
    EXPECT_NEAR(total, 1.0, 1e-12);
    EXPECT_LE(static_cast<int>(h.size()), o.modes);
  }
  // A frame of 3000 boxes (a burst of false positives) is cut to 40 bearings: about ten
  // thousand triplets, not 4.5e9; the answer is still at most `modes` hypotheses.
  std::vector<BearingObservation> burst = Observe(map, {7, 3, 0.2});
  for (int k = 0; k < 3000; ++k) burst.push_back({k % 2 ? "chair" : "window", rng.Uniform(-kPi, kPi)});
  EXPECT_LE(static_cast<int>(reloc.Hypotheses(burst).size()), o.modes);
  // Fewer than three bearings of classes the map has: nothing to resect.
  EXPECT_TRUE(reloc.Hypotheses({{"door", 0.1}, {"board", 1.0}, {"plant", 2.0}}).empty());
}

TEST(BearingRelocalizer, SeedsAtTheStartThenWhenTheBearingsStopFitting) {
  const FloorPlan map = Room();
  const SemanticMcl mcl(map, FilterOptions{}, SemanticMclOptions{});
  ResectionOptions o;
  o.cooldown_frames = 5;
  BearingRelocalizer reloc(map, mcl, o);
  EXPECT_TRUE(reloc.ShouldSeed(1.0));  // the start: no seeding yet
  reloc.Seeded();
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(reloc.ShouldSeed(1.0)) << k;  // the bearings fit
  // They stop fitting: within two frames w_fast falls below half w_slow (1 - 0.5 * 0.99
  // = 0.505 against 0.95 after one; 0.26 against 0.90 after two).
  EXPECT_FALSE(reloc.ShouldSeed(0.01));
  EXPECT_TRUE(reloc.ShouldSeed(0.01));
  reloc.Seeded();
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(reloc.ShouldSeed(0.01)) << k;  // the cooldown
  // A filter started from a prior waits for the trigger.
  BearingRelocalizer prior(map, mcl, o, /*seed_at_start=*/false);
  EXPECT_FALSE(prior.ShouldSeed(1.0));
  ResectionOptions bad = o;
  bad.modes = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("resection.modes"), std::string::npos) << error;
  EXPECT_THROW(BearingRelocalizer(map, mcl, bad), std::invalid_argument);
}

// resection.check_frames: a round every check_frames frames although the bearings fit;
// a check that finds the filter confirmed keeps the trigger's averages and cooldown, so
// a collapse right after it still fires at once.
TEST(BearingRelocalizer, ChecksEveryCheckFramesWithoutRestartingTheTrigger) {
  const FloorPlan map = Room();
  const SemanticMcl mcl(map, FilterOptions{}, SemanticMclOptions{});
  ResectionOptions o;
  o.cooldown_frames = 5;
  o.check_frames = 10;
  BearingRelocalizer reloc(map, mcl, o);
  EXPECT_TRUE(reloc.ShouldSeed(1.0));
  reloc.Seeded();
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < 9; ++k) EXPECT_FALSE(reloc.ShouldSeed(1.0)) << round << " " << k;
    EXPECT_TRUE(reloc.ShouldSeed(1.0)) << round;  // the tenth frame: a check
    reloc.Seeded(/*reseeded=*/false);              // the filter was confirmed
  }
  EXPECT_FALSE(reloc.ShouldSeed(0.01));
  EXPECT_TRUE(reloc.ShouldSeed(0.01));  // the trigger, its cooldown long past
  reloc.Seeded();
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(reloc.ShouldSeed(0.01)) << k;  // a re-seeding restarts it
  ResectionOptions bad = o;
  bad.check_frames = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("check_frames"), std::string::npos) << error;
}

// resection.accumulate: advantages below confirm_nats add up while the same place (carried
// by the estimate's motion) stays ahead of the estimate; a place the estimate beats, or
// that is not among the round's hypotheses, starts again; without it each round stands
// alone.
TEST(BearingRelocalizer, AccumulatesTheAdvantageOfAHypothesisThatKeepsTheLead) {
  const FloorPlan map = Room();
  const SemanticMcl mcl(map, FilterOptions{}, SemanticMclOptions{});
  ResectionOptions o;  // confirm_nats 13.8, min_separation 1 m / 0.5 rad
  PoseEstimate now;
  now.x = 1, now.y = 1, now.theta = 0;
  const PoseHypothesis there{4, 1, 0.5, 1};
  {
    BearingRelocalizer alone(map, mcl, o);
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(alone.Confirmed(now, 0.0, {there}, {8.0})) << k;
    EXPECT_FALSE(alone.Confirmed(now, 0.0, {there}, {14.0}));  // one round past the margin
  }
  o.accumulate = true;
  BearingRelocalizer reloc(map, mcl, o);
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {there}, {8.0}));  // 8
  // The estimate moved 1 m ahead and turned by 0.1 rad; the hypothesis moved with it in
  // its own frame: (4 + cos 0.5, 1 + sin 0.5), heading 0.6.
  PoseEstimate moved = now;
  moved.x = 2, moved.theta = 0.1;
  const PoseHypothesis carried{4 + std::cos(0.5), 1 + std::sin(0.5), 0.6, 1};
  EXPECT_FALSE(reloc.Confirmed(moved, 0.0, {carried}, {8.0}));  // 16 > 13.8: re-seed
  reloc.Seeded(/*reseeded=*/true);                           // which starts the sum again
  EXPECT_TRUE(reloc.Confirmed(moved, 0.0, {carried}, {8.0}));   // 8
  EXPECT_TRUE(reloc.Confirmed(moved, 0.0, {carried}, {-1.0}));  // the estimate wins: 0
  EXPECT_TRUE(reloc.Confirmed(moved, 0.0, {carried}, {8.0}));   // 8
  const PoseHypothesis elsewhere{carried.x, carried.y + 2, carried.theta, 1};
  EXPECT_TRUE(reloc.Confirmed(moved, 0.0, {elsewhere}, {8.0}));  // another place leads: 8
  const PoseHypothesis turned{elsewhere.x, elsewhere.y, elsewhere.theta + 1.0, 1};
  EXPECT_TRUE(reloc.Confirmed(moved, 0.0, {turned}, {8.0}));  // turned by more than 0.5 rad: 8
  EXPECT_FALSE(reloc.Confirmed(moved, 0.0, {turned}, {8.0}));  // the same again: 16

  // Every hypothesis of a round keeps its own sum: a place second in one round, behind
  // another, goes on adding; one the estimate beats drops out.
  reloc.Seeded(/*reseeded=*/true);
  const PoseHypothesis a{4, 1, 0.5, 1}, b{1, 4, -1.0, 1}, c{-2, 1, 2.0, 1};
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {a, b, c}, {7.0, 6.0, -3.0}));  // a 7, b 6, c behind
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {b, a, c}, {7.0, 5.0, 4.0}));   // b 13, a 12, c 4
  EXPECT_FALSE(reloc.Confirmed(now, 0.0, {c, b}, {5.0, 1.0}));         // c 9, b 14 > 13.8
  reloc.Seeded(/*reseeded=*/true);
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {a, b}, {7.0, 6.0}));
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {a, b}, {-1.0, 6.0}));  // the strongest behind: a drops, b 12
  EXPECT_TRUE(reloc.Confirmed(now, 0.0, {a, b}, {7.0, 1.0}));   // a 7 again, b 13
  EXPECT_FALSE(reloc.Confirmed(now, 0.0, {a, b}, {7.0, 1.0}));  // a 14
}

}  // namespace
}  // namespace semloc
