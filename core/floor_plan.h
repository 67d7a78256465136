// The prior map the pipeline localizes in: the floor plan's walls and the semantic map
// M = {(x_n, y_n, c_n)} of the seed, with each object's box kept for drawing.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace semloc {

struct Wall {
  std::vector<Eigen::Vector2d> points;  // polyline, metres
  double height_m = 3.0;
};

struct MapObject {
  std::string class_name;
  double x = 0, y = 0, z = 0;  // z: bottom of the box
  double yaw = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // along the object's x, y, z
};

struct OccupancyGrid;  // core/occupancy_grid.h

struct FloorPlan {
  std::vector<Wall> walls;
  std::vector<MapObject> objects;
  // Set when the world is a map_server map (scenario `world.map`): the grid itself, and
  // `walls` are the boundaries of its occupied cells (OccupiedBoundaries). Free space is
  // then the grid's free cells, and the laser pipeline localizes in this grid.
  std::shared_ptr<const OccupancyGrid> grid;
};

// The pose the evaluator compares against; never given to the pipeline.
struct GroundTruthPose {
  double t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0;
};

struct KidnapEvent {
  double t = 0;
  double x = 0, y = 0, theta = 0;
};

}  // namespace semloc
