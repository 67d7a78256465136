#include "bench/harness/reloc_scene.h"

#include <cstdio>
#include <algorithm>
#include <cmath>

#include "bench/harness/options.h"
#include "core/error.h"

namespace semloc::harness {

std::vector<std::unique_ptr<Scene>> LoadScenes(const std::vector<std::string>& files,
                                               const std::vector<std::string>& overrides, bool allow_camera) {
  if (files.empty()) throw InputError("<command line>", 0, "expected at least one scenario");
  std::vector<std::unique_ptr<Scene>> scenes;
  for (const std::string& f : files) {
    auto s = std::make_unique<Scene>();
    s->scenario = sim::LoadScenario(f, overrides);
    const PipelineOptions pipeline = ReadPipelineOptions(s->scenario);
    s->pipeline = pipeline;
    s->camera = allow_camera && pipeline.method == "semantic";
    if (s->camera && !s->scenario.sensors.camera.enabled) {
      throw InputError(f, 0, "camera relocation (localization.method: semantic) needs a camera (sensors.camera)");
    }
    if (!s->camera && pipeline.method != "laser") {
      throw InputError(f, 0, allow_camera ? "relocation needs localization.method: laser (Relo-Net) or semantic "
                                            "(bearing resection)"
                                          : "Relo-Net needs localization.method: laser");
    }
    if (!s->camera && !s->scenario.sensors.laser.enabled) {
      throw InputError(f, 0, "relocation needs a laser (sensors.laser)");
    }
    if (!scenes.empty() && s->camera != scenes.front()->camera) {
      throw InputError(f, 0, std::string("a ") + (s->camera ? "camera" : "laser") + " scene among " +
                                 (s->camera ? "laser" : "camera") + " scenes: one eval takes scenes of one kind");
    }
    s->grid = RasterizeFloorPlan(s->scenario.world, pipeline.laser_grid_resolution_m, pipeline.laser_height_m);
    s->world = std::make_unique<sim::CollisionWorld>(s->scenario.world);
    s->free = std::make_unique<sim::FreeSpace>(s->grid, kSampleClearanceM);
    const OccupancyGrid& g = s->grid;
    if (s->free->cells().empty()) throw InputError(f, 0, "no free space with clearance for relocation poses");
    s->bounds.name = s->scenario.name;
    s->bounds.x_min = g.origin_x;
    s->bounds.x_max = g.origin_x + g.width * g.resolution_m;
    s->bounds.y_min = g.origin_y;
    s->bounds.y_max = g.origin_y + g.height * g.resolution_m;
    scenes.push_back(std::move(s));
  }
  return scenes;
}

std::vector<std::unique_ptr<Scene>> ScenesOfModel(const std::vector<std::string>& files,
                                                  const std::vector<std::string>& overrides, const RelocationNet& net,
                                                  const std::string& model) {
  auto scenes = LoadScenes(files, overrides);
  CheckScenesOfModel(scenes, net, model);
  return scenes;
}

void CheckScenesOfModel(const std::vector<std::unique_ptr<Scene>>& scenes, const RelocationNet& net,
                        const std::string& model) {
  if (net.scenes().size() != scenes.size()) {
    throw InputError(model, 0, "the model knows " + std::to_string(net.scenes().size()) + " scene(s), " +
                                   std::to_string(scenes.size()) + " scenario(s) given");
  }
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (net.scenes()[i].name != scenes[i]->scenario.name) {
      throw InputError(model, 0, "scene " + std::to_string(i + 1) + " of the model is '" + net.scenes()[i].name +
                                     "', the scenario given is '" + scenes[i]->scenario.name + "'");
    }
  }
}

std::vector<Eigen::Vector2d> Sites(const Scene& s, int count) {
  std::vector<Eigen::Vector2d> candidates;
  for (int cell : s.free->cells()) {
    const int cx = cell % s.grid.width, cy = cell / s.grid.width;
    if (s.free->DistanceM(cx, cy) >= kSiteClearanceM) candidates.push_back(s.grid.CellCentre(cx, cy));
  }
  if (candidates.empty()) throw InputError(s.scenario.file, 0, "no free space with 0.6 m clearance for sites");
  const Eigen::Vector2d centre((s.bounds.x_min + s.bounds.x_max) / 2, (s.bounds.y_min + s.bounds.y_max) / 2);
  std::vector<double> nearest(candidates.size(), INFINITY);
  std::vector<Eigen::Vector2d> sites;
  size_t pick = 0;
  for (size_t i = 0; i < candidates.size(); ++i)
    if ((candidates[i] - centre).norm() < (candidates[pick] - centre).norm()) pick = i;
  while (static_cast<int>(sites.size()) < count) {
    sites.push_back(candidates[pick]);
    for (size_t i = 0; i < candidates.size(); ++i) nearest[i] = std::min(nearest[i], (candidates[i] - sites.back()).norm());
    pick = static_cast<size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
  }
  return sites;
}

std::string SiteName(int site, int scene) {
  std::string n(1, static_cast<char>('A' + site % 26));
  if (site >= 26) n += std::to_string(site / 26);
  return n + "_" + std::to_string(scene + 1);
}

RelocationNet LoadModel(const std::string& path) {
  RelocationNet net = RelocationNet::Load(path);
  if (!net.checksum_verified()) {
    std::fprintf(stderr, "warning: %s: no checksum (a model written before models carried one): its parameters "
                         "cannot be verified; train it again to add one\n", path.c_str());
  }
  return net;
}

}  // namespace semloc::harness
