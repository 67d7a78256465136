// The scenes `semloc reloc` works in (internal to the harness): each scenario with its
// occupancy grid at the laser's height, its Bullet world, its free space and the
// pipeline options `semloc run` reads from it; and the relocation sites spread over it.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "core/occupancy_grid.h"
#include "localization/pipeline.h"
#include "localization/reloc/relocation_net.h"
#include "sim/relocation_data.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::harness {

inline constexpr double kSampleClearanceM = 0.35;  // training poses keep this far from obstacles
inline constexpr double kSiteClearanceM = 0.6;

inline double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Scene {
  sim::Scenario scenario;
  OccupancyGrid grid;
  std::unique_ptr<sim::CollisionWorld> world;
  std::unique_ptr<sim::FreeSpace> free;  // cells with kSampleClearanceM clearance
  SceneBounds bounds;
  // The scenario's localization settings, as semloc run reads them (the filter, the
  // laser model, localization.filter.laser.verify): every trial runs this pipeline.
  PipelineOptions pipeline;
  // localization.method: semantic -- the trials run the camera pipeline on the
  // scenario's camera and IMU (or odometry), and bearing resection is the relocalizer;
  // else the laser pipeline and Relo-Net.
  bool camera = false;
};

// Laser scenes (localization.method: laser); with allow_camera, camera scenes
// (semantic) too, all of one kind: a mix is an error naming the first of the other kind.
std::vector<std::unique_ptr<Scene>> LoadScenes(const std::vector<std::string>& files,
                                               const std::vector<std::string>& overrides, bool allow_camera = false);
// The scenes must be the model's scenes, in order (an error naming the model if not).
void CheckScenesOfModel(const std::vector<std::unique_ptr<Scene>>& scenes, const RelocationNet& net,
                        const std::string& model);
// The scenarios' scenes, which must be the model's scenes in order.
std::vector<std::unique_ptr<Scene>> ScenesOfModel(const std::vector<std::string>& files,
                                                  const std::vector<std::string>& overrides, const RelocationNet& net,
                                                  const std::string& model);
// Sites A, B, C, ...: greedy farthest-point picks over the cells with kSiteClearanceM,
// starting from the one nearest the map centre -- spread over the whole free space.
std::vector<Eigen::Vector2d> Sites(const Scene& s, int count);
std::string SiteName(int site, int scene);
// RelocationNet::Load, with a warning on stderr when the file carries no checksum (a
// model written before they were) and its parameters cannot be verified.
RelocationNet LoadModel(const std::string& path);

}  // namespace semloc::harness
