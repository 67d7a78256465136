// Every options struct validates itself (Ceres' pattern): IsValid names the violated
// constraint, and the class that takes the struct refuses an invalid one.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/floor_plan.h"
#include "localization/frontend/box_tracker.h"
#include "localization/frontend/spherical_ransac.h"
#include "localization/laser/grid_mapping.h"
#include "localization/laser/mode_verifier.h"
#include "localization/localizer.h"

namespace semloc {
namespace {

template <class Options>
std::string ErrorOf(const Options& o) {
  std::string e;
  EXPECT_FALSE(o.IsValid(&e));
  return e;
}

TEST(Options, DefaultsAreValidAndEachViolationIsNamed) {
  std::string e;
  EXPECT_TRUE(PipelineOptions{}.IsValid(&e)) << e;
  EXPECT_TRUE(ModeVerifierOptions{}.IsValid(&e)) << e;
  EXPECT_TRUE(TrackerOptions{}.IsValid(&e)) << e;
  EXPECT_TRUE(RansacOptions{}.IsValid(&e)) << e;
  EXPECT_TRUE(GridMappingOptions{}.IsValid(&e)) << e;

  ModeVerifierOptions v;
  v.drop_nats = v.decide_nats - 1;
  EXPECT_EQ(ErrorOf(v), "Violated constraint: verify.drop_nats >= decide_nats");
  TrackerOptions t;
  t.max_size_ratio = 0.5;
  EXPECT_EQ(ErrorOf(t), "Violated constraint: tracker.max_size_ratio >= 1");
  RansacOptions r;
  r.min_correspondences = 7;
  EXPECT_EQ(ErrorOf(r), "Violated constraint: ransac.min_correspondences >= 8");
  GridMappingOptions g;
  g.free_p = 0.9;
  EXPECT_EQ(ErrorOf(g), "Violated constraint: mapping.0 < free_p < occupied_p < 1");
  SemanticMclOptions sm;
  sm.drift_sigma_rad = -0.01;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.drift_sigma_rad in [0, pi]");
  sm.drift_sigma_rad = NAN;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.drift_sigma_rad in [0, pi]");
  sm = {};
  sm.drift_tau_s = 0;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.drift_tau_s > 0");
  sm = {};
  sm.gyro_bias_sigma_rad_s = -0.01;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.gyro_bias_sigma_rad_s in [0, 1]");
  sm.gyro_bias_sigma_rad_s = NAN;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.gyro_bias_sigma_rad_s in [0, 1]");
  sm = {};
  sm.gyro_bias_walk_rad_s_sqrt_s = INFINITY;
  EXPECT_EQ(ErrorOf(sm), "Violated constraint: semantic.gyro_bias_walk_rad_s_sqrt_s in [0, 1]");

  // The pipeline's own fields, and its parts' -- only the chosen method's.
  PipelineOptions p;
  p.prior_sigma_xy = 0;
  EXPECT_EQ(ErrorOf(p), "Violated constraint: pipeline.prior_sigma_xy > 0");
  p = {};
  p.laser.max_beams = 0;
  EXPECT_TRUE(p.IsValid(&e));  // the semantic method does not use the laser model
  p.method = "laser";
  EXPECT_EQ(ErrorOf(p).rfind("Violated constraint: laser.max_beams", 0), 0u) << ErrorOf(p);
  p = {};
  p.tracker.min_track_length = 0;
  EXPECT_EQ(ErrorOf(p), "Violated constraint: tracker.min_track_length >= 1");
  p.method = "laser";
  EXPECT_TRUE(p.IsValid(&e)) << e;
}

TEST(Options, TheClassesRefuseInvalidOptions) {
  FloorPlan plan;
  plan.walls = {Wall{{{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}}, 2.0}};
  PipelineOptions p;
  p.filter.particles = 0;
  EXPECT_THROW(MakeLocalizer(plan, p), std::invalid_argument);
  p = {};
  p.method = "no such method";
  EXPECT_THROW(MakeLocalizer(plan, p), std::invalid_argument);
  EXPECT_THROW(BoxTracker(EquirectCamera{}, TrackerOptions{0}), std::invalid_argument);
  GridMappingOptions g;
  g.resolution_m = -1;
  EXPECT_THROW(BuildOccupancyGrid({}, {}, g), std::invalid_argument);
}

}  // namespace
}  // namespace semloc
