#include "sim/relocation_data.h"

#include <cmath>

#include "core/angles.h"

namespace semloc::sim {

FreeSpace::FreeSpace(const OccupancyGrid& grid, double clearance_m)
    : grid_(grid), distance_(ObstacleDistanceCells(grid)) {
  for (int cy = 0; cy < grid_.height; ++cy)
    for (int cx = 0; cx < grid_.width; ++cx)
      if (grid_.at(cx, cy) == OccupancyGrid::kFree && DistanceM(cx, cy) >= clearance_m)
        cells_.push_back(cy * grid_.width + cx);
}

bool FreeSpace::Clear(double x, double y, double clearance_m) const {
  int cx, cy;
  return grid_.CellOf(x, y, &cx, &cy) && grid_.at(cx, cy) == OccupancyGrid::kFree && DistanceM(cx, cy) >= clearance_m;
}

std::optional<ScanSequence> SampleApproach(const FreeSpace& space, const CollisionWorld& world, LaserModel* laser,
                                           double rate_hz, int scans, Rng* rng) {
  const OccupancyGrid& g = space.grid();
  const std::vector<int>& cells = space.cells();
  const double dt = 1.0 / rate_hz;
  const int cell = cells[rng->UniformInt(static_cast<int>(cells.size()))];
  const Eigen::Vector2d c = g.CellCentre(cell % g.width, cell / g.width);
  const double x = c.x() + rng->Uniform(-0.5, 0.5) * g.resolution_m;
  const double y = c.y() + rng->Uniform(-0.5, 0.5) * g.resolution_m;
  const double theta = rng->Uniform(-kPi, kPi);
  const bool rotate = rng->Uniform() < 0.5;
  const double dtheta = (rng->Uniform() < 0.5 ? -1 : 1) * rng->Uniform(0.3, 1.0) * dt;  // 0.3-1 rad/s
  const double step = rotate ? 0.0 : rng->Uniform(0.2, 0.6) * dt;                      // 0.2-0.6 m/s
  ScanSequence out;
  out.scans.resize(scans);
  out.truth.resize(scans);
  for (int k = 0; k < scans; ++k) {
    const int back = scans - 1 - k;  // scans before the newest
    out.truth[k] = {x - back * step * std::cos(theta), y - back * step * std::sin(theta), theta - back * dtheta};
    // Scanned before the clearance check: a spent draw uses up its scan's noise too.
    out.scans[k] = laser->Scan(world, out.truth[k], k * dt);
    if (back > 0 && !space.Clear(out.truth[k].x(), out.truth[k].y(), 0.2)) return std::nullopt;
  }
  return out;
}

ScanSequence RotateInPlace(const CollisionWorld& world, LaserModel* laser, OdometryModel* odometry,
                           const Eigen::Vector2d& site, double theta0, double omega, int n, double rate_hz) {
  ScanSequence out;
  out.scans.resize(n);
  out.truth.resize(n);
  out.odom.resize(n);
  for (int i = 0; i < n; ++i) {
    const double ti = i / rate_hz;
    out.truth[i] = {site.x(), site.y(), WrapAngle(theta0 + omega * ti)};
    out.scans[i] = laser->Scan(world, out.truth[i], ti);
    out.odom[i] = odometry->Step(ti, {0, 0, i == 0 ? 0.0 : omega / rate_hz});
  }
  return out;
}

}  // namespace semloc::sim
