// Run videos: what the filter believed, frame by frame. A VideoRecorder takes the run's
// frames (the particles, sampled; the estimate with its covariance; the truth; the
// bearings MCL weighed or the laser scan; the camera frame with its boxes when images
// exist) at up to `fps` per second of the run, and keeps them compressed in memory. It
// writes them as a dump (particles.bin, docs/metrics.md#run-outputs) that ReadVideoDump
// reads back, and renders them into an MP4 (H.264 through OpenCV's FFmpeg backend, or
// MPEG-4 part 2 where that is missing): the map with the cloud coloured by weight, the
// estimate and its 2-sigma ellipse, the truth, the rays, an inset of the camera frame
// and a strip of the error over time with a cursor.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"

namespace semloc::harness {

struct VideoOptions {
  double fps = 15;         // video frames per second
  double duration_s = 0;   // the video's length: 0 plays the run in real time
  double still_s = -1;     // >= 0: one frame, the first recorded at or after this run time, as PNG
  int particles = 1000;    // particles kept per frame (every k-th)
};

struct VideoFrameData {
  double t = 0;
  Eigen::Vector3d truth = Eigen::Vector3d::Zero(), estimate = Eigen::Vector3d::Zero();  // x, y, yaw
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // of the estimate's position
  bool localized = false;
  double error_m = 0, mode_mass = 0;
  std::vector<std::array<float, 3>> particles;  // x, y, weight
  std::vector<std::pair<std::string, float>> bearings;  // class, bearing (rad, robot frame)
  std::vector<Eigen::Vector2f> scan;  // laser endpoints, robot frame
  const CameraFrame* camera = nullptr;  // drawn into the inset when it has an image
};

class VideoRecorder {
 public:
  // The map drawn once as the background (a map_server world: its grid).
  VideoRecorder(const FloorPlan& map, const VideoOptions& options, const std::string& title);
  ~VideoRecorder();
  VideoRecorder(VideoRecorder&&) noexcept;
  // Kept when at least 1 / fps of run time has passed since the frame kept last.
  void Add(const VideoFrameData& frame);
  long frames() const;
  // The dump, written atomically.
  void WriteDump(const std::string& path) const;
  // The MP4 (via a temporary name), or with options.still_s >= 0 one frame as PNG;
  // returns the seconds it took.
  double Render(const std::string& path, const VideoOptions& options) const;

 private:
  friend VideoRecorder ReadVideoDump(const std::string& path);
  VideoRecorder();
  struct State;
  std::unique_ptr<State> s_;
};

// A dump written by WriteDump; throws InputError naming the file and what is wrong.
VideoRecorder ReadVideoDump(const std::string& path);

}  // namespace semloc::harness
