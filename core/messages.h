// The pipeline's input contract: what a robot's sensors deliver. The simulator
// produces these live; a recorded dataset replays them through the same FrameSource.
// Nothing here carries ground truth.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/equirect.h"

namespace semloc {

// One IMU sample in the body frame (x forward, y left, z up).
struct ImuSample {
  double t = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // specific force, gravity included
};

// Wheel odometry as the integrated pose in the odometry frame (as ROS nav_msgs/Odometry).
struct OdomSample {
  double t = 0;
  double x = 0, y = 0, theta = 0;
};

// A bounding box on the equirectangular image: centre (u, v) and size (w, h) in pixels.
// u is in [0, W); a box crossing the +-180 degree seam keeps its centre in [0, W) and
// its full width, so u - w/2 < 0 or u + w/2 > W means it wraps around the seam.
struct Detection {
  std::string class_name;
  double u = 0, v = 0, w = 0, h = 0;
  double score = 0;  // detector confidence in [0, 1]
};

// A feature point seen in this frame. Points with the same id in consecutive frames
// are a correspondence (which may be wrong: an outlier).
struct FeatureObservation {
  int64_t id = 0;
  double u = 0, v = 0;  // pixel
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitX();  // unit vector, camera frame
};

// Detections and synthetic feature points are in the pixels of `camera`; the rendered
// image (BGR, 8 bit; empty when the camera renders none) may have another size.
struct CameraFrame {
  EquirectCamera camera;
  std::vector<Detection> detections;
  std::vector<FeatureObservation> features;
  cv::Mat image;
};

// A planar laser scan; beam i points at angle_min + i * angle_increment in the laser's
// frame, which is mounted at (mount_x, mount_y) facing mount_yaw in the robot frame (ROS:
// the tf transform from the robot's base frame to the scan's frame). A range >=
// range_max (or < range_min) is "no return".
struct LaserScan {
  double t = 0;
  double angle_min = 0, angle_increment = 0;
  double range_min = 0, range_max = 0;
  double mount_x = 0, mount_y = 0, mount_yaw = 0;
  std::vector<float> ranges;
};

// Everything that arrived up to time t: the IMU and odometry samples since the previous
// frame, the camera frame taken at t (if any) and the newest laser scan (if any).
struct SensorFrame {
  int64_t index = 0;
  double t = 0;
  std::vector<ImuSample> imu;
  std::vector<OdomSample> odom;
  std::optional<CameraFrame> camera;
  std::optional<LaserScan> scan;
};

// Which of a frame's streams a consumer reads (a Localizer: LocalizerTraits in
// localization/localizer.h), so that a source may produce only those: the simulator
// leaves the others out of every frame.
struct SensorStreams {
  bool detections = true;  // camera frames' boxes
  bool features = true;    // camera frames' synthetic feature points
  bool images = true;      // camera frames' rendered images
  bool imu = true, odometry = true, laser = true;
  bool operator==(const SensorStreams&) const = default;
  bool Any() const { return detections || features || images || imu || odometry || laser; }
  // The streams on in both; those on here and off in o.
  SensorStreams And(const SensorStreams& o) const {
    return {detections && o.detections, features && o.features, images && o.images,
            imu && o.imu,               odometry && o.odometry, laser && o.laser};
  }
  SensorStreams Without(const SensorStreams& o) const {
    return And({!o.detections, !o.features, !o.images, !o.imu, !o.odometry, !o.laser});
  }
  // "detections, imu" -- the streams on, in this order ("none" when none is).
  std::string Describe() const {
    std::string text;
    for (const auto& [on, name] : {std::pair{detections, "detections"}, {features, "feature points"}, {images, "images"},
                                   {imu, "imu"}, {odometry, "odometry"}, {laser, "laser"}})
      if (on) text += (text.empty() ? "" : ", ") + std::string(name);
    return text.empty() ? "none" : text;
  }
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills *frame with the next frame; false at the end of the stream.
  virtual bool Next(SensorFrame* frame) = 0;
};

}  // namespace semloc
