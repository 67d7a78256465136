// Box tracking on the equirectangular image (the seed's §IV-C): boxes of consecutive
// frames correspond when (1) their centres are close, (2) their sizes are almost the
// same and (3) their labels are equal. Each track runs a constant-velocity Kalman filter
// on its centre, state (u, v, du/dt, dv/dt) in pixels, with the box centre as position
// measurement and the mean image velocity of the feature points inside the box as
// velocity measurement. Tracks are born from unmatched boxes, coast through up to
// max_missed_frames misses, are deleted after that, and are used only once they are
// min_track_length frames long. u wraps at the seam: innovations are taken modulo W.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/equirect.h"
#include "core/messages.h"

namespace semloc {

struct TrackerOptions {
  double max_center_distance_px = 80;  // condition 1, at 1920 px width (scaled with W)
  double max_size_ratio = 1.6;         // condition 2: w and h within this factor
  int max_missed_frames = 5;
  int min_track_length = 3;
  double center_sigma_px = 20;         // box-centre measurement noise
  double velocity_sigma_px_s = 10;     // feature-velocity measurement noise
  double accel_sigma_px_s2 = 400;      // white-acceleration process noise

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

// Bearing of a box centre, radians, counter-clockwise (core/equirect.h).
inline double BoxBearing(const Detection& d, const EquirectCamera& camera) { return camera.BearingFromU(d.u); }

// Horizontal pixel difference a - b taken the short way round the seam.
double WrapPixels(double a_minus_b, int width);

// True when pixel (u, v) lies inside the box (seam-aware).
bool InsideBox(const Detection& box, double u, double v, int width);

struct Track {
  int id = 0;
  std::string class_name;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();  // u, v, du, dv
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  double w = 0, h = 0;
  int length = 0, missed = 0;
  bool updated = false;
};

class BoxTracker {
 public:
  BoxTracker(const EquirectCamera& camera, const TrackerOptions& options);
  // velocities[i]: mean feature velocity (px/s) inside detections[i], if any.
  void Step(double t, const std::vector<Detection>& detections,
            const std::vector<std::optional<Eigen::Vector2d>>& velocities);
  // Confirmed tracks updated by a box this frame.
  std::vector<const Track*> Confirmed() const;
  const std::vector<Track>& tracks() const { return tracks_; }

 private:
  void Predict(Track* track, double dt) const;
  EquirectCamera camera_;
  TrackerOptions options_;
  std::vector<Track> tracks_;
  double last_t_ = 0;
  bool started_ = false;
  int next_id_ = 0;
};

}  // namespace semloc
