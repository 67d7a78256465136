#include "localization/frontend/image_features.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace semloc {

bool ParseFeatureMethod(const std::string& name, FeatureMethod* method) {
  if (name == "synthetic") *method = FeatureMethod::kSynthetic;
  else if (name == "akaze") *method = FeatureMethod::kAkaze;
  else if (name == "orb") *method = FeatureMethod::kOrb;
  else return false;
  return true;
}

const char* FeatureMethodName(FeatureMethod method) {
  switch (method) {
    case FeatureMethod::kSynthetic: return "synthetic";
    case FeatureMethod::kAkaze: return "akaze";
    case FeatureMethod::kOrb: return "orb";
  }
  return "?";
}

bool ImageFeatureOptions::IsValid(std::string* error) const {
  if (max_features < 8) return ViolatedConstraint(error, "image_features", "max_features >= 8");
  if (!(ratio > 0 && ratio <= 1)) return ViolatedConstraint(error, "image_features", "ratio in (0, 1]");
  if (max_hamming < 1) return ViolatedConstraint(error, "image_features", "max_hamming >= 1");
  if (!(akaze_threshold > 0) || !std::isfinite(akaze_threshold)) {
    return ViolatedConstraint(error, "image_features", "akaze_threshold > 0");
  }
  if (orb_fast_threshold < 1) return ViolatedConstraint(error, "image_features", "orb_fast_threshold >= 1");
  return true;
}

ImageFeatureTracker::ImageFeatureTracker(FeatureMethod method, const ImageFeatureOptions& options)
    : options_(CheckedOptions(options)) {
  if (method == FeatureMethod::kAkaze) {
    detector_ = cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(options.akaze_threshold));
  } else {
    detector_ = cv::ORB::create(options.max_features, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                                options.orb_fast_threshold);
  }
  matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING, options.cross_check);
}

ImageFeatureTracker::~ImageFeatureTracker() = default;

std::vector<FeatureObservation> ImageFeatureTracker::Track(const cv::Mat& image, const EquirectCamera& camera,
                                                           StageTimes* times) {
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  if (options_.fused) {
    ScopedStageTimer timer(times, "features_detect");
    detector_->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
    if (static_cast<int>(keypoints.size()) > options_.max_features) {
      // Keep the strongest, with their descriptor rows.
      std::vector<int> order(keypoints.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return keypoints[a].response > keypoints[b].response; });
      order.resize(options_.max_features);
      std::vector<cv::KeyPoint> kept;
      cv::Mat rows;
      for (int i : order) {
        kept.push_back(keypoints[i]);
        rows.push_back(descriptors.row(i));
      }
      keypoints = std::move(kept);
      descriptors = rows;
    }
  } else {
    {
      ScopedStageTimer timer(times, "features_detect");
      detector_->detect(grey, keypoints);
      cv::KeyPointsFilter::retainBest(keypoints, options_.max_features);
    }
    ScopedStageTimer timer(times, "features_describe");
    detector_->compute(grey, keypoints, descriptors);
  }

  std::vector<int64_t> ids(keypoints.size(), -1);
  if (!previous_descriptors_.empty() && !descriptors.empty()) {
    ScopedStageTimer timer(times, "features_match");
    std::vector<cv::DMatch> candidates;
    if (options_.cross_check) {
      matcher_->match(descriptors, previous_descriptors_, candidates);
    } else {
      std::vector<std::vector<cv::DMatch>> knn;
      matcher_->knnMatch(descriptors, previous_descriptors_, knn, 2);
      for (const auto& m : knn) {
        if (m.size() == 2 && m[0].distance < options_.ratio * m[1].distance) candidates.push_back(m[0]);
        if (m.size() == 1) candidates.push_back(m[0]);
      }
    }
    // One-to-one: a previous keypoint goes to its closest current match.
    std::vector<int> best(previous_ids_.size(), -1);
    std::vector<float> best_distance(previous_ids_.size(), 1e30f);
    for (const cv::DMatch& m : candidates) {
      if (m.distance > options_.max_hamming) continue;
      if (m.distance < best_distance[m.trainIdx]) {
        best_distance[m.trainIdx] = m.distance;
        best[m.trainIdx] = m.queryIdx;
      }
    }
    for (size_t p = 0; p < best.size(); ++p) {
      if (best[p] < 0) continue;
      ids[best[p]] = previous_ids_[p];
    }
  }

  const EquirectCamera grid{grey.cols, grey.rows};
  const double su = static_cast<double>(camera.width) / grey.cols, sv = static_cast<double>(camera.height) / grey.rows;
  std::vector<FeatureObservation> out(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    if (ids[i] < 0) ids[i] = next_id_++;
    const double u = keypoints[i].pt.x + 0.5, v = keypoints[i].pt.y + 0.5;
    out[i].id = ids[i];
    out[i].u = u * su;
    out[i].v = v * sv;
    out[i].bearing = grid.DirectionFromPixel(u, v);
  }
  previous_descriptors_ = descriptors;
  previous_ids_ = std::move(ids);
  return out;
}

}  // namespace semloc
