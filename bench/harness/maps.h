// `semloc map export | build` and `semloc import carmen`: real maps and real laser logs
// in and out (ROS map_server maps, CARMEN logs; docs/scenario-format.md "Maps" and
// docs/dataset-format.md "CARMEN logs").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace semloc::harness {

struct MapExportArgs {
  std::string scenario;
  std::string output;  // FILE.yaml (and FILE.pgm beside it)
  std::vector<std::string> overrides;
  double resolution_m = 0.05;  // floor-plan worlds; a map world keeps its own grid
  bool quiet = false;
};
int RunMapExport(const MapExportArgs& args);

struct MapBuildArgs {
  std::string dataset;
  std::string output;  // FILE.yaml
  double resolution_m = 0.05;
  double max_range_m = 30;
  bool quiet = false;
};
int RunMapBuild(const MapBuildArgs& args);

struct ImportCarmenArgs {
  std::string log;     // LOG or LOG.gz
  std::string output;  // dataset directory
  double angle_min_deg = -90;
  double angle_increment_deg = 0.5;
  double range_max_m = 0;  // 0: the log's PARAM robot_front_laser_max, else 80
  // Simulated odometry (logs without raw odometry): Probabilistic Robotics' alphas.
  double alpha1 = 0.02, alpha2 = 0.01, alpha3 = 0.02, alpha4 = 0.01;
  uint64_t seed = 1;
  bool quiet = false;
};
int RunImportCarmen(const ImportCarmenArgs& args);

}  // namespace semloc::harness
