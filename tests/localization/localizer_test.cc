// The registry of methods: the built-ins by name, a method registered by a user run the
// same way, the traits the harness reads, and plugins that cannot be loaded refused.
#include "localization/localizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "core/error.h"
#include "localization/laser_localizer.h"
#include "localization/plugin.h"
#include "localization/semantic_localizer.h"

namespace semloc {
namespace {

FloorPlan Room() {
  FloorPlan plan;
  plan.walls = {Wall{{{0, 0}, {6, 0}, {6, 4}, {0, 4}, {0, 0}}, 2.5}};
  MapObject door;
  door.class_name = "door";
  door.y = 1.5, door.yaw = 1.5708, door.size = {0.9, 0.05, 2.1};
  plan.objects = {door};
  return plan;
}

// A method of the user's: the estimate is the frame's time along x, its stage "walk".
class Walker final : public Localizer {
 public:
  FrameEstimate Process(const SensorFrame& frame) override {
    ScopedStageTimer timer(&times_, "walk");
    FrameEstimate e;
    e.t = frame.t;
    e.pose.x = frame.t;
    e.pose.localized = true;
    return e;
  }
  const StageTimes& times() const override { return times_; }

 private:
  StageTimes times_;
};

TEST(Localizer, TheRegistryHoldsTheBuiltInsAndTakesAUsersMethod) {
  const std::vector<std::string> names = LocalizerNames();
  for (const char* name : {"fused", "laser", "plugin", "semantic"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  PipelineOptions o;
  o.filter.particles = 200;
  for (const char* name : {"semantic", "fused", "laser"}) {
    o.method = name;
    const std::unique_ptr<Localizer> l = MakeLocalizer(Room(), o);
    SensorFrame frame;
    frame.t = 0.1;
    frame.odom = {{0.1, 0, 0, 0}};
    const FrameEstimate e = l->Process(frame);
    EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y)) << name;
    EXPECT_EQ(l->SampleParticles(50).size(), 50u) << name;  // every 4th of 200
  }
  EXPECT_NE(dynamic_cast<LaserLocalizer*>(MakeLocalizer(Room(), o).get()), nullptr);

  RegisterLocalizer("walker", {[](const FloorPlan&, const PipelineOptions&) -> std::unique_ptr<Localizer> {
                                 return std::make_unique<Walker>();
                               },
                               [](const PipelineOptions&, bool) {
                                 LocalizerTraits t;
                                 t.consumed = SensorStreams{false, false, false, false, true, false};
                                 t.features = "time";
                                 return t;
                               },
                               nullptr});
  o.method = "walker";
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  const std::unique_ptr<Localizer> w = MakeLocalizer(Room(), o);
  SensorFrame frame;
  frame.t = 2.5;
  EXPECT_EQ(w->Process(frame).pose.x, 2.5);
  EXPECT_EQ(w->times().Stats("walk").count, 1u);
  EXPECT_EQ(TraitsOf(o, true).features, "time");
  EXPECT_EQ(TraitsOf(o, true).consumed.Describe(), "odometry");

  o.method = "no such method";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("no such method"), std::string::npos) << error;
  EXPECT_THROW(MakeLocalizer(Room(), o), std::invalid_argument);
  EXPECT_THROW(TraitsOf(o, true), std::invalid_argument);
}

TEST(Localizer, TraitsSayWhatEachBuiltInReadsAndWhichBoundIsItsOwn) {
  PipelineOptions o;
  const LocalizerTraits semantic = TraitsOf(o, /*odometry_available=*/false);
  EXPECT_EQ(semantic.consumed.Describe(), "detections, feature points, imu, odometry");
  EXPECT_EQ(semantic.features, "synthetic");
  EXPECT_TRUE(semantic.feature_points);
  EXPECT_EQ(semantic.bound_model, "semantic");
  o.method = "laser";
  o.feature_points = false;
  const LocalizerTraits laser = TraitsOf(o, true);
  EXPECT_EQ(laser.consumed.Describe(), "odometry, laser");
  EXPECT_EQ(laser.bound_model, "laser");
  EXPECT_FALSE(laser.feature_points);
  o.method = "fused";
  EXPECT_EQ(TraitsOf(o, true).bound_model, "");
  EXPECT_NE(TraitsOf(o, true).why_no_bound.find("fused"), std::string::npos);
  o.method = "plugin";  // a plugin without a library is not valid
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("plugin_library"), std::string::npos) << error;
}

TEST(Localizer, APluginThatCannotBeLoadedIsAnErrorNamingIt) {
  auto message = [](const std::string& path) -> std::string {
    try {
      LoadLocalizerPlugin(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string missing = message("/nonexistent/libmissing.so");
  EXPECT_EQ(missing.rfind("/nonexistent/libmissing.so: cannot load the localization plugin", 0), 0u) << missing;
  // A shared library that is not a plugin: zlib, which every semloc build links.
  const std::string zlib = message("libz.so.1");
  EXPECT_NE(zlib.find("not a semloc localization plugin: no entry point semloc_localizer_plugin"), std::string::npos)
      << zlib;
}

}  // namespace
}  // namespace semloc
