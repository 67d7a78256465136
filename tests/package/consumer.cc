// Uses each installed library once: a scenario parsed by semloc::sim, its world
// rasterised by semloc::core, and semloc::localization's filter run on its first frames.
#include <cmath>
#include <cstdio>

#include "core/occupancy_grid.h"
#include "localization/mcl/semantic_mcl.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"

int main() {
  const semloc::sim::Scenario scenario = semloc::sim::ParseScenario(R"(name: consumer
seed: 3
duration: 2
world:
  walls:
    - {points: [[0, 0], [8, 0], [8, 6], [0, 6], [0, 0]], height: 3.0}
  objects:
    - {class: door,  x: 0.0, y: 2.0, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: board, x: 8.0, y: 3.0, z: 0.9, yaw: 1.5708, size: [2.0, 0.05, 1.2]}
    - {class: chair, x: 4.0, y: 4.0, yaw: 0.0, size: [0.45, 0.45, 0.9]}
trajectory: {waypoints: [[1, 1], [7, 1]], speed: 0.8, camera_height: 1.2}
sensors: {camera: {rate: 10, width: 480, height: 240}}
)", "consumer.yaml");
  const semloc::OccupancyGrid grid = semloc::RasterizeFloorPlan(scenario.world, 0.05, 0.3);
  semloc::sim::Simulator simulator(scenario);
  semloc::SemanticMcl mcl(scenario.world, semloc::FilterOptions{}, semloc::SemanticMclOptions{});
  mcl.InitializeUniform();
  semloc::SensorFrame frame;
  int frames = 0;
  while (simulator.Next(&frame) && frames < 5) ++frames;
  const semloc::PoseEstimate e = mcl.Estimate();
  // The chair (at (4, 4), 0.9 m tall) is cut by the 0.3 m scan plane; (2, 3) is open floor.
  auto cell = [&](double x, double y) {
    int cx = -1, cy = -1;
    return grid.CellOf(x, y, &cx, &cy) ? grid.at(cx, cy) : int8_t{-2};
  };
  const bool ok = cell(4, 4) == semloc::OccupancyGrid::kOccupied && cell(2, 3) == semloc::OccupancyGrid::kFree &&
                  frames == 5 && std::isfinite(e.x) && mcl.size() == semloc::FilterOptions{}.particles;
  std::printf("grid %d x %d, chair cell %d, floor cell %d, %d frames, %d particles: %s\n", grid.width, grid.height,
              cell(4, 4), cell(2, 3), frames, mcl.size(), ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
