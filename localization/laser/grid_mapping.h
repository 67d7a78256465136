// Occupancy-grid mapping with known poses (Thrun, Burgard, Fox: Probabilistic
// Robotics, Table 9.1): per-cell log-odds, every beam traced from the sensor to its
// endpoint (cv::LineIterator, 8-connected), the cells it crosses made more likely free
// and the endpoint cell (a return) more likely occupied. No-return beams are skipped.
// The result is thresholded as map_server thresholds an image: p > occupied_p
// occupied, p < free_p free, else unknown (never-seen cells have p = 0.5).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"

namespace semloc {

struct GridMappingOptions {
  double resolution_m = 0.05;
  double log_odds_occupied = 0.85;  // added at an endpoint (p 0.7)
  double log_odds_free = -0.4;      // added to every cell a beam crosses (p 0.4)
  double log_odds_clamp = 8;        // |l| bound, so a cell can change its mind
  double max_range_m = 30;          // returns beyond this are not used
  double margin_m = 1.0;            // around every pose and endpoint
  double occupied_p = 0.65, free_p = 0.196;

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

// poses[k]: the laser's pose (x, y, theta) in the world when scans[k] was taken.
OccupancyGrid BuildOccupancyGrid(const std::vector<LaserScan>& scans, const std::vector<Eigen::Vector3d>& poses,
                                 const GridMappingOptions& options = {});

}  // namespace semloc
