// ROS map_server maps (an image plus a YAML) in and out, interpreted exactly as ROS 1
// map_server's image_loader.cpp does (docs/scenario-format.md, "Maps"):
//   grey = mean of the channels, in double (alpha averaged in with the colour in mode
//   trinary, left out in mode scale, as map_server does); with negate, 255 - grey;
//   p = (255 - grey) / 255.0; p > occupied_thresh -> occupied; p < free_thresh -> free;
//   otherwise unknown (mode trinary). Image row 0 is the top of the map: grid row
//   height - 1. Mode `scale` keeps the in-between cells' value 1 + 98 (p - free) /
//   (occ - free) as map_server does, unknown where the pixel's last channel is 0
//   (semloc treats in-between cells as unknown); `raw` is refused.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "core/occupancy_grid.h"

namespace semloc {

struct MapServerParams {
  std::string image;  // as written in the YAML (relative to the YAML's folder)
  double resolution_m = 0.05;
  double origin_x = 0, origin_y = 0, origin_yaw = 0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";  // trinary | scale
};

// The pixels of a decoded image (8-bit grey, BGR or BGRA) as grid cells.
OccupancyGrid DecodeMapImage(const cv::Mat& image, const MapServerParams& params);

// Reads FILE.yaml and its image (PGM P2/P5, PNG, anything OpenCV reads). Throws
// InputError naming the file, line and key for a bad YAML, a missing or unreadable
// image, or values out of range.
OccupancyGrid LoadMapServerMap(const std::string& yaml_path);

// Writes FILE.yaml and FILE.pgm (P5) as ROS map_saver does: free 254, occupied 0,
// unknown 205, occupied_thresh 0.65, free_thresh 0.196, negate 0, so that map_server
// (and LoadMapServerMap) read back the same grid. In-between values (mode scale) are
// written as unknown. Both files via temporary names.
void SaveMapServerMap(const OccupancyGrid& grid, const std::string& yaml_path);

}  // namespace semloc
