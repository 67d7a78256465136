// PNG plots drawn with OpenCV: the floor plan with its objects and trajectories (like
// the seed's Fig. 7), and simple line charts. Written via a temporary name.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"

namespace semloc::harness {

struct Track {
  std::string label;
  std::vector<Eigen::Vector2d> xy;
  std::array<int, 3> rgb = {0, 0, 255};
};

// An image as PNG; and a camera frame's image with its detection boxes drawn (scaled
// from the detections' pixel grid to the image's).
void WriteImagePng(const std::string& path, const cv::Mat& image);
void WriteDetectionsPng(const std::string& path, const CameraFrame& frame);

void WriteFloorPlanPng(const std::string& path, const FloorPlan& plan, const std::vector<Track>& tracks,
                       const std::string& title);

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::array<int, 3> rgb = {0, 0, 255};
};

void WriteLinePlotPng(const std::string& path, const std::vector<Series>& series, const std::string& title,
                      const std::string& x_label, const std::string& y_label);

}  // namespace semloc::harness
