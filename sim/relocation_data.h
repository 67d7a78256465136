// The data a relocalizer is trained and tested on, simulated in a scenario's world:
// poses drawn over the free space (with clearance from the nearest obstacle), the scans
// of a short motion ending at each, and the scans and odometry of a robot rotating in
// place at a site (the seed-2 relocation trials). The harness turns them into the
// relocalization CNN's inputs and trials; nothing here knows the CNN.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/rng.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

// The free cells of a grid and their distance to the nearest occupied cell.
class FreeSpace {
 public:
  // The cells poses are drawn from: free, at least clearance_m from an obstacle.
  FreeSpace(const OccupancyGrid& grid, double clearance_m);
  const OccupancyGrid& grid() const { return grid_; }
  const std::vector<int>& cells() const { return cells_; }  // index cy * width + cx
  // Metres, rounded to float (as the likelihood field stores it).
  float DistanceM(int cx, int cy) const {
    return static_cast<float>(distance_[static_cast<size_t>(cy) * grid_.width + cx] * grid_.resolution_m);
  }
  // (x, y) in a free cell at least clearance_m from an obstacle.
  bool Clear(double x, double y, double clearance_m) const;

 private:
  OccupancyGrid grid_;
  std::vector<float> distance_;  // in cells (ObstacleDistanceCells)
  std::vector<int> cells_;
};

// A sequence of scans, oldest first, with the pose each was taken at and, where the
// motion was driven, the odometry at each.
struct ScanSequence {
  std::vector<LaserScan> scans;
  std::vector<Eigen::Vector3d> truth;
  std::vector<OdomSample> odom;  // empty when not simulated
};

// A pose uniform over `space`'s cells (uniform within the cell, any heading) and the
// `scans` scans at the laser's rate ending there, from a short motion before it:
// rotating in place at 0.3-1 rad/s (half of the draws) or driving forward at 0.2-0.6 m/s.
// Nothing (the draw is spent) when an earlier pose of the motion is not 0.2 m clear.
std::optional<ScanSequence> SampleApproach(const FreeSpace& space, const CollisionWorld& world, LaserModel* laser,
                                           double rate_hz, int scans, Rng* rng);

// n scans at the laser's rate and the odometry at each, of a robot rotating in place
// at `site` from heading theta0 at omega rad/s.
ScanSequence RotateInPlace(const CollisionWorld& world, LaserModel* laser, OdometryModel* odometry,
                           const Eigen::Vector2d& site, double theta0, double omega, int n, double rate_hz);

}  // namespace semloc::sim
