// The composed semantic localization pipeline of the seed (Pathak et al.): boxes ->
// bearings; feature correspondences (synthetic points, or AKAZE / ORB matched on the
// frame's image by ImageFeatureTracker) -> spherical RANSAC -> inliers tagged by box ->
// box velocities; per-box constant-velocity Kalman tracks; MCL on the floor plan with an
// IMU (or wheel odometry) motion model. With feature_points = false the raw boxes go
// straight to MCL (the seed's baseline, its ref. [13]). Every stage runs under a timer.
// It never sees ground truth: its inputs are the FloorPlan and SensorFrames.
// method = kLaser instead runs AMCL-style laser MCL (localization/laser/) on the map's
// occupancy grid (a map_server world's own grid, or the floor plan rasterised at the
// laser's height) with wheel odometry.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"
#include "core/stage_timer.h"
#include "localization/frontend/box_tracker.h"
#include "localization/frontend/image_features.h"
#include "localization/frontend/spherical_ransac.h"
#include "localization/laser/laser_mcl.h"
#include "localization/laser/mode_verifier.h"
#include "localization/mcl/semantic_mcl.h"

namespace semloc {

enum class LocalizationMethod { kSemantic, kLaser };

// Global relocalization for the laser method (seed 2): pose hypotheses (one guess, or
// the weighted modes of a multi-modal one) from the newest scans, oldest first -- the
// harness plugs Relocation-Net in, so this library never links torch. Called once at the start (global initialisation) and whenever the scans stop
// fitting the map: AMCL's short- against long-term average of the per-beam likelihood,
// w_fast < (1 - trigger) w_slow. At the start every particle is then seeded within
// radius_m and +-half_angle_rad of the hypotheses (LaserMcl::InitializeAround); later
// only lost_fraction of them, so that a wrong guess (or a false alarm) costs the filter
// part of its particles, not the pose.
struct RelocalizerOptions {
  // Returns no hypothesis when it has no guess; the function itself empty: no relocalizer.
  std::function<std::vector<PoseHypothesis>(const std::vector<const LaserScan*>&)> guess;
  int scans = 3;
  double radius_m = 2.0, half_angle_rad = 0.5;
  double trigger = 0.5;
  double alpha_slow = 0.05, alpha_fast = 0.5;
  int cooldown_scans = 30;  // no second relocalization sooner
  double lost_fraction = 0.5;
};

struct PipelineOptions {
  LocalizationMethod method = LocalizationMethod::kSemantic;
  bool feature_points = true;
  // Where feature points come from: the frame's synthetic points, or AKAZE / ORB on the
  // frame's image (a frame without an image then has no feature points).
  FeatureMethod features = FeatureMethod::kSynthetic;
  ImageFeatureOptions image_features;
  bool use_odometry = true;  // wheel odometry drives the motion model when present
  bool global_init = true;   // uniform over the free space; else the prior below
  double prior_x = 0, prior_y = 0, prior_theta = 0, prior_sigma_xy = 0.5, prior_sigma_theta = 0.2;
  FilterOptions filter;          // the particle filter, either method
  SemanticMclOptions semantic;   // kSemantic: the bearing and IMU models
  LaserMclOptions laser;         // kLaser: the likelihood field
  ModeVerifierOptions laser_verifier;  // kLaser: off unless enabled
  double laser_height_m = 0.3;         // kLaser: the scan plane the floor plan is cut at
  double laser_grid_resolution_m = 0.05;  // kLaser: cells of the rasterised floor plan
  RelocalizerOptions relocalizer;
  TrackerOptions tracker;
  RansacOptions ransac;
};

struct FrameEstimate {
  double t = 0;
  PoseEstimate pose;
  int observations = 0;     // bearings given to MCL this frame
  int keypoints = 0;        // image modes: keypoints kept this frame
  int correspondences = 0;  // feature pairs into RANSAC
  int inliers = 0;
  bool relocalized = false;  // laser method: particles re-seeded around a relocalizer guess
};

class Pipeline {
 public:
  Pipeline(const FloorPlan& map, const PipelineOptions& options);
  FrameEstimate Process(const SensorFrame& frame);
  LocalizationMethod method() const { return options_.method; }
  const StageTimes& times() const { return times_; }

 private:
  std::vector<std::optional<Eigen::Vector2d>> FeatureVelocities(const CameraFrame& cam, double dt, FrameEstimate* est);
  FrameEstimate ProcessLaser(const SensorFrame& frame);

  PipelineOptions options_;
  std::optional<SemanticMcl> mcl_;  // kSemantic
  std::unique_ptr<LaserMcl> laser_mcl_;  // kLaser
  std::unique_ptr<ModeVerifier> verifier_;  // kLaser, when laser_verifier.enabled
  void MaybeRelocalize(FrameEstimate* est);
  std::deque<LaserScan> recent_scans_;  // for the relocalizer
  AugmentedMcl scan_fit_{0.05, 0.5};    // kidnap detector: slow / fast beam-likelihood averages
  bool relocalized_once_ = false;
  int scans_since_relocalization_ = 0;
  std::optional<PoseEstimate> last_pose_;  // reported last (the filters' EstimateNear)
  std::optional<BoxTracker> tracker_;
  std::unique_ptr<ImageFeatureTracker> image_tracker_;
  Rng ransac_rng_;
  StageTimes times_;
  std::optional<CameraFrame> previous_camera_;
  std::optional<OdomSample> last_odom_;
  double last_t_ = 0;
  bool started_ = false;
};

}  // namespace semloc
