// `semloc map export | build`, `semloc import carmen | rosbag` and `semloc export
// rosbag`: real maps and real laser logs in and out (ROS map_server maps, CARMEN logs,
// ROS 1 bags; docs/scenario-format.md "Maps" and docs/dataset-format.md "CARMEN logs",
// "ROS 1 bags").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/carmen_log.h"
#include "core/dataset.h"
#include "core/rosbag/rosbag_io.h"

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
  // Unset: decided from the log (core/carmen_log.h, CarmenLog::geometry_rule).
  std::optional<double> angle_min_deg, angle_increment_deg;
  double range_max_m = 0;  // 0: the log's PARAM robot_front_laser_max, else 80
  double rate_hz = CarmenOptions{}.rate_hz;  // of synthesised timestamps
  // Choose the increment whose map of the scans along the logged poses is sharpest
  // (fewest occupied cells), print every candidate's score, and warn when it is not the
  // decided one (EstimateCarmenGeometry).
  bool estimate_geometry = false;
  // Simulated odometry (logs without raw odometry): Probabilistic Robotics' alphas.
  double alpha1 = 0.02, alpha2 = 0.01, alpha3 = 0.02, alpha4 = 0.01;
  DatasetMeta::Storage format = DatasetMeta::Storage::kCsv;  // CSV files or sensors.bin
  uint64_t seed = 1;
  bool quiet = false;
};
int RunImportCarmen(const ImportCarmenArgs& args);

struct ImportRosbagArgs {
  std::string bag;
  std::string output;  // dataset directory
  RosbagTopics topics;
  bool strict = false;  // a damaged sample is an error, not skipped and counted
  bool quiet = false;
  DatasetMeta::Storage format = DatasetMeta::Storage::kCsv;  // CSV files or sensors.bin
};
int RunImportRosbag(const ImportRosbagArgs& args);

struct ExportRosbagArgs {
  std::string dataset;
  std::string output;  // BAG
  RosbagTopics topics;
  bool quiet = false;
};
int RunExportRosbag(const ExportRosbagArgs& args);

// A beam geometry and how well the log's scans agree with each other along its poses
// with it.
struct GeometryScore {
  double angle_min = 0, angle_increment = 0;  // rad
  // The map of every other scan (BuildOccupancyGrid, 0.05 m), and the mean distance of
  // the remaining scans' endpoints from its nearest occupied cell, each truncated at
  // 0.5 m: small when the scans draw the same walls.
  double held_out_m = 0;
  long occupied = 0;  // occupied cells of the map of all of them (for the record)
};
// The candidates, in increasing increment: 0.25, 0.5 and 1 deg, 180 / n and 180 / (n - 1)
// deg, each starting at -90 deg and centred on 0, and the decided geometry (candidates
// within 1e-6 rad merged); each scored on up
// to `max_scans` scans spread over the log. (Fewest occupied cells is not a fair score:
// a fan narrower than the laser's packs the same endpoints closer together.)
std::vector<GeometryScore> ScoreCarmenGeometries(const CarmenLog& log, int max_scans = 400);

}  // namespace semloc::harness
