// The seed's image front end: OpenCV AKAZE (or ORB) keypoints detected and described
// on each equirectangular frame and matched to the previous frame's (Lowe's ratio test
// or a cross-check, one-to-one). A matched keypoint inherits the id of the keypoint it
// matched, a new one gets a fresh id, so the output is the same FeatureObservation
// stream as the synthetic feature points and everything downstream (correspondences by
// id, spherical RANSAC, tagging by box) is shared.
//
// Pixels: OpenCV keypoint (x, y) is the centre of pixel (x, y), i.e. the continuous
// equirectangular coordinate (x + 0.5, y + 0.5) of the image; bearings come from the
// image's own grid and (u, v) are scaled to the detections' grid (`camera`).
//
// Stages timed: features_detect, features_describe, features_match. With AKAZE,
// OpenCV 4.6's compute() rebuilds the nonlinear scale space that detect() built (its
// public API cannot share it), so `fused: true` makes one detectAndCompute call,
// timed as features_detect (docs/performance.md has both costs).
#pragma once

#include <opencv2/core/mat.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/stage_timer.h"

namespace cv {
class Feature2D;
class DescriptorMatcher;
}  // namespace cv

namespace semloc {

enum class FeatureMethod { kSynthetic, kAkaze, kOrb };

// "synthetic", "akaze", "orb"; false for anything else.
bool ParseFeatureMethod(const std::string& name, FeatureMethod* method);
const char* FeatureMethodName(FeatureMethod method);

struct ImageFeatureOptions {
  int max_features = 1500;        // strongest kept per frame (by detector response)
  double ratio = 0.8;             // Lowe's ratio test (second-best distance ratio)
  bool cross_check = false;       // mutual nearest neighbours instead of the ratio test
  int max_hamming = 96;           // matches with a larger descriptor distance are dropped
  double akaze_threshold = 0.001; // AKAZE detector response threshold (OpenCV default)
  int orb_fast_threshold = 20;    // ORB's FAST threshold (OpenCV default)
  bool fused = false;             // one detectAndCompute call (see above)

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

class ImageFeatureTracker {
 public:
  ImageFeatureTracker(FeatureMethod method, const ImageFeatureOptions& options);
  ~ImageFeatureTracker();
  ImageFeatureTracker(const ImageFeatureTracker&) = delete;
  ImageFeatureTracker& operator=(const ImageFeatureTracker&) = delete;

  // image: 8-bit BGR or grey equirectangular frame. camera: the detections' grid.
  std::vector<FeatureObservation> Track(const cv::Mat& image, const EquirectCamera& camera, StageTimes* times);

 private:
  ImageFeatureOptions options_;
  cv::Ptr<cv::Feature2D> detector_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
  cv::Mat previous_descriptors_;
  std::vector<int64_t> previous_ids_;
  int64_t next_id_ = 0;
};

}  // namespace semloc
