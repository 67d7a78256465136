// The semantic MCL's spatial index and threads change nothing: weights equal a
// brute-force evaluation of the seed's likelihood over every map object (to the
// likelihood table's interpolation, < 1e-5 in log-likelihood per observation), bit for
// bit the same for any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/angles.h"
#include "core/rng.h"
#include "localization/laser/laser_mcl.h"
#include "localization/mcl/semantic_mcl.h"
#include "sim/sensors/camera_model.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc {
namespace {

FloorPlan BigMap() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {80, 0}, {80, 60}, {0, 60}, {0, 0}}, 3.0});
  Rng rng(5);
  const char* classes[] = {"door", "window", "chair"};
  for (int i = 0; i < 400; ++i) {
    MapObject o;
    o.class_name = classes[i % 3];
    o.x = rng.Uniform(0, 80), o.y = rng.Uniform(0, 60);
    p.objects.push_back(o);
  }
  MapObject lone;  // a class with a single object: most particles see it out of range
  lone.class_name = "board", lone.x = 5, lone.y = 5;
  p.objects.push_back(lone);
  return p;
}

// Eq. 4 with a von Mises bearing density and an outlier mixture, over every object.
double BruteLogLikelihood(const FloorPlan& map, const SemanticMclOptions& o, double px, double py, double th,
                          const std::vector<BearingObservation>& z) {
  const double kappa = 1 / (o.bearing_sigma_rad * o.bearing_sigma_rad), eps = o.outlier_prob;
  double sum = 0;
  for (const auto& b : z) {
    double best = -1;
    bool any = false;
    const double a = th + b.bearing_rad;
    for (const MapObject& m : map.objects) {
      if (m.class_name != b.class_name) continue;
      any = true;
      const double dx = m.x - px, dy = m.y - py, r = std::hypot(dx, dy);
      best = std::max(best, r > o.max_range_m || r < 1e-6 ? 0.0 : (std::cos(a) * dx + std::sin(a) * dy) / r);
    }
    if (!any) best = -1;
    const double inlier = (1 - eps) * std::sqrt(kappa / kTwoPi) * std::exp(kappa * (best - 1));
    sum += std::log(inlier + eps / kTwoPi);
  }
  return sum;
}

// 3000 particles spread uniformly over the map, then one update with z (no augmented MCL:
// the weights are the likelihoods alone).
std::unique_ptr<SemanticMcl> UpdatedFilter(const FloorPlan& map, const SemanticMclOptions& o, int threads,
                                           const std::vector<BearingObservation>& z) {
  FilterOptions filter;
  filter.particles = 3000;
  filter.threads = threads;
  filter.alpha_fast = 0;
  auto mcl = std::make_unique<SemanticMcl>(map, filter, o);
  mcl->InitializeUniform();
  EXPECT_TRUE(mcl->Update(z));
  return mcl;
}

TEST(MclIndex, WeightsEqualBruteForceForAnyThreadCount) {
  const FloorPlan map = BigMap();
  const std::vector<BearingObservation> z = {{"door", 0.3}, {"window", -1.0}, {"chair", 2.5}, {"board", 0.0},
                                             {"plant", 1.0}};
  std::vector<std::vector<double>> weights;
  for (int threads : {1, 2, 3}) {
    const SemanticMclOptions o;
    const std::unique_ptr<SemanticMcl> filter = UpdatedFilter(map, o, threads, z);
    const SemanticMcl& mcl = *filter;
    weights.push_back(mcl.weights());
    if (threads == 1) {
      std::vector<double> lw(mcl.size());
      double mx = -INFINITY, total = 0;
      for (int i = 0; i < mcl.size(); ++i) {
        lw[i] = BruteLogLikelihood(map, o, mcl.x()[i], mcl.y()[i], mcl.theta()[i], z);
        mx = std::max(mx, lw[i]);
      }
      for (double& v : lw) total += (v = std::exp(v - mx));
      // 5 observations x 1e-5, on both sides of the normalisation: 1e-4 relative.
      for (int i = 0; i < mcl.size(); ++i) EXPECT_NEAR(mcl.weights()[i], lw[i] / total, 1e-4 * (lw[i] / total) + 1e-15) << i;
    }
  }
  EXPECT_EQ(weights[0], weights[1]);  // bit for bit
  EXPECT_EQ(weights[0], weights[2]);
}

// filter.semantic.box_centre: each bearing predicted to the centre of the box the
// simulator projects the object to (sim::ProjectBox, from the corners' azimuths with
// atan2), not to the object's centre; no candidate from a particle on its footprint.
// Objects of every size and yaw, from boards 3 m wide and 5 cm deep to 1 cm posts.
TEST(MclIndex, BoxCentreWeightsAreTheSimulatorsBoxCentresForAnyThreadCount) {
  FloorPlan map = BigMap();
  Rng rng(9);
  for (MapObject& o : map.objects) {
    o.yaw = rng.Uniform(-kPi, kPi);
    o.size = {rng.Uniform(0.01, 3.0), rng.Uniform(0.01, 1.5), 1.0};
  }
  map.objects[0].size = {3.0, 0.05, 1.2};  // a board
  const EquirectCamera camera;
  SemanticMclOptions o;
  o.box_centre = true;
  const std::vector<BearingObservation> z = {{"door", 0.3}, {"window", -1.0}, {"chair", 2.5}, {"board", 0.0}};
  std::vector<double> weights[3];
  double moved = 0;  // the largest difference of a best cosine from the seed's model's
  for (int threads : {1, 2, 3}) {
    const std::unique_ptr<SemanticMcl> filter = UpdatedFilter(map, o, threads, z);
    const SemanticMcl& mcl = *filter;
    weights[threads - 1] = mcl.weights();
    if (threads > 1) continue;
    std::vector<double> lw(mcl.size());
    double mx = -INFINITY, total = 0;
    const double kappa = 1 / (o.bearing_sigma_rad * o.bearing_sigma_rad), eps = o.outlier_prob;
    for (int i = 0; i < mcl.size(); ++i) {
      const double px = mcl.x()[i], py = mcl.y()[i], th = mcl.theta()[i];
      lw[i] = 0;
      for (const auto& b : z) {
        double best = -1, centre_best = -1;
        for (const MapObject& m : map.objects) {
          if (m.class_name != b.class_name) continue;
          const double r = std::hypot(m.x - px, m.y - py);
          const auto box = sim::ProjectBox(m, camera, {px, py, 1.2}, th);
          const double cosine = r > o.max_range_m || !box ? 0.0 : std::cos(b.bearing_rad - camera.BearingFromU(box->u));
          best = std::max(best, cosine);
          centre_best = std::max(centre_best, r > o.max_range_m ? 0.0 : std::cos(th + b.bearing_rad - std::atan2(m.y - py, m.x - px)));
        }
        moved = std::max(moved, std::abs(best - centre_best));
        lw[i] += std::log((1 - eps) * std::sqrt(kappa / kTwoPi) * std::exp(kappa * (best - 1)) + eps / kTwoPi);
      }
      // The scalar path (LogLikelihood) is the batched one's, to the table's interpolation.
      EXPECT_NEAR(mcl.LogLikelihood(z, px, py, th), lw[i], 4e-5) << i;
      mx = std::max(mx, lw[i]);
    }
    for (double& v : lw) total += (v = std::exp(v - mx));
    for (int i = 0; i < mcl.size(); ++i) EXPECT_NEAR(mcl.weights()[i], lw[i] / total, 1e-4 * (lw[i] / total) + 1e-15) << i;
  }
  EXPECT_GT(moved, 0.01);  // the two models differ here
  EXPECT_EQ(weights[0], weights[1]);  // bit for bit
  EXPECT_EQ(weights[0], weights[2]);
}

// filter.semantic.drift_sigma: the drift-aware update writes each particle's drifts from
// the thread that scores it; weights and drifts are the same for any thread count.
TEST(MclIndex, DriftWeightsAndStatesAreTheSameForAnyThreadCount) {
  const FloorPlan map = BigMap();
  const std::vector<BearingObservation> z = {{"door", 0.3}, {"window", -1.0}, {"chair", 2.5}, {"board", 0.0}};
  std::vector<double> weights[3], drifts[3];
  for (int threads : {1, 2, 3}) {
    FilterOptions filter;
    filter.particles = 3000;
    filter.threads = threads;
    SemanticMclOptions o;
    o.drift_sigma_rad = 0.05;
    SemanticMcl mcl(map, filter, o);
    mcl.InitializeUniform();
    for (int k = 0; k < 3; ++k) {
      mcl.PredictOdometry({k * 0.1, 0, 0, 0}, {k * 0.1 + 0.1, 0.05, 0, 0.01});
      ASSERT_TRUE(mcl.Update(z));
    }
    weights[threads - 1] = mcl.weights();
    for (int i = 0; i < mcl.size(); i += 7)
      for (int j = 0; j < static_cast<int>(map.objects.size()); j += 5) drifts[threads - 1].push_back(mcl.Drift(i, j)[0]);
  }
  EXPECT_EQ(weights[0], weights[1]);
  EXPECT_EQ(weights[0], weights[2]);
  EXPECT_EQ(drifts[0], drifts[1]);
  EXPECT_EQ(drifts[0], drifts[2]);
  EXPECT_GT(*std::max_element(drifts[0].begin(), drifts[0].end()), 0);  // some bearing moved a drift
}

TEST(MclIndex, LaserUpdateIsTheSameForAnyThreadCount) {
  const sim::Scenario room = sim::ParseScenario(semloc::testing::RoomScenarioYaml(), "room.yaml");
  const OccupancyGrid grid = RasterizeFloorPlan(room.world, 0.05, 0.3);
  const sim::CollisionWorld world(room.world);
  sim::LaserModel laser(room.sensors.laser, 3);
  const LaserScan scan = laser.Scan(world, {4.0, 2.5, 0.4}, 0);
  std::vector<std::vector<double>> w;
  for (int threads : {1, 2}) {
    FilterOptions filter;
    filter.particles = 4000;
    filter.threads = threads;
    LaserMcl mcl(grid, filter, {});
    mcl.InitializeUniform();
    ASSERT_TRUE(mcl.Update(scan));
    w.push_back(mcl.weights());
  }
  EXPECT_EQ(w[0], w[1]);
}

}  // namespace
}  // namespace semloc
