// The composed semantic localization pipeline of the seed (Pathak et al.): boxes ->
// bearings; feature correspondences (synthetic points, or AKAZE / ORB matched on the
// frame's image by ImageFeatureTracker) -> spherical RANSAC -> inliers tagged by box ->
// box velocities; per-box constant-velocity Kalman tracks; MCL on the floor plan with an
// IMU (or wheel odometry) motion model. With feature_points = false the raw boxes go
// straight to MCL (the seed's baseline, its ref. [13]). Every stage runs under a timer.
// It never sees ground truth: its inputs are the FloorPlan and SensorFrames.
// method = kLaser instead runs AMCL-style laser MCL (localization/laser/) on the map's
// occupancy grid (a map_server world's own grid, or the floor plan rasterised at the
// laser's height) with wheel odometry. method = kFused runs the semantic pipeline and
// weighs the same particles by every laser scan too (LaserModel on the floor plan
// rasterised at the laser's height): one filter, both likelihoods, each tempered by its
// own options (semantic.fusion / smoothing_lambda, laser.independent_beams). A scenario's
// `method: fused` starts the bearings from fusion geometric, smoothing_lambda 0.3 and
// box_centre (bench/harness/options.cc; docs/scenario-format.md); these structs' own
// defaults are the semantic method's.
#pragma once

#include <array>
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
#include "localization/laser/relocalizer.h"
#include "localization/mcl/bearing_resection.h"
#include "localization/mcl/semantic_mcl.h"

namespace semloc {

enum class LocalizationMethod { kSemantic, kLaser, kFused };
// "semantic", "laser", "fused": the scenario's localization.method.
const char* LocalizationMethodName(LocalizationMethod method);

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
  SemanticMclOptions semantic;   // kSemantic, kFused: the bearing and IMU models
  LaserMclOptions laser;         // kLaser, kFused: the likelihood field
  ModeVerifierOptions laser_verifier;  // kLaser: off unless enabled
  double laser_height_m = 0.3;         // kLaser, kFused: the scan plane the floor plan is cut at
  double laser_grid_resolution_m = 0.05;  // kLaser, kFused: cells of the rasterised floor plan
  // kLaser: global relocalization (localization/laser/relocalizer.h); none without a
  // predictor. The harness plugs Relocation-Net in, so this library never links torch.
  Relocalizer::Predictor relocalizer_predictor;
  RelocalizerOptions relocalizer;
  TrackerOptions tracker;
  RansacOptions ransac;
  // kSemantic, kFused: camera-only global relocalization by bearing resection, off
  // unless enabled (localization/mcl/bearing_resection.h).
  ResectionOptions resection;

  // Every part's own IsValid (the method's), then the pipeline's own fields.
  bool IsValid(std::string* error) const;
};

struct FrameEstimate {
  double t = 0;
  PoseEstimate pose;
  int observations = 0;     // bearings given to MCL this frame (kLaser: 1 for a scan weighed)
  bool scan_weighed = false;  // kLaser, kFused: a scan with a valid beam weighed the particles
  int keypoints = 0;        // image modes: keypoints kept this frame
  int correspondences = 0;  // feature pairs into RANSAC
  int inliers = 0;
  bool relocalized = false;  // particles re-seeded around a relocalizer's guesses (laser: Relocation-Net; semantic: resection)
  std::vector<BearingObservation> bearings;  // kSemantic: what MCL weighed this frame
};

// The streams Pipeline::Process reads under these options; a source may leave out the
// others (the simulator then does not simulate them). Semantic: the boxes, the feature
// points (synthetic) or images (AKAZE / ORB) when feature_points is on, and odometry when
// use_odometry -- the IMU only when there is no odometry to use (odometry_available: the
// source has it). Laser: the scans and odometry. Fused: the semantic streams and the scans.
SensorStreams ConsumedStreams(const PipelineOptions& options, bool odometry_available);

class Pipeline {
 public:
  Pipeline(const FloorPlan& map, const PipelineOptions& options);
  // Parts refer to each other (the resection relocalizer to the filter and map): fixed in place.
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  // kLaser on a given occupancy grid (instead of the map rasterised at laser_height_m).
  // (kFused needs the floor plan: its bearings are matched to the plan's objects.)
  Pipeline(const OccupancyGrid& grid, const PipelineOptions& options);
  FrameEstimate Process(const SensorFrame& frame);
  LocalizationMethod method() const { return options_.method; }
  const StageTimes& times() const { return times_; }
  // The active filter's particles as (x, y, weight): every k-th of them, k the smallest
  // stride that keeps at most max_count; empty before the first frame.
  std::vector<std::array<float, 3>> SampleParticles(int max_count) const;
  // kLaser: the filter (nullptr for kSemantic and kFused).
  const LaserMcl* laser_filter() const { return laser_mcl_.get(); }
  // kSemantic, kFused: the bearing filter (nullptr for kLaser).
  const SemanticMcl* semantic_filter() const { return mcl_ ? &*mcl_ : nullptr; }
  // kLaser with a relocalizer: the modes its rounds answered that were not finite or not
  // in the map's free space, and so seeded nothing.
  long rejected_relocalizer_modes() const { return rejected_relocalizer_modes_; }
  // kLaser with a relocalizer: the round of queries finished last.
  const std::optional<Relocalizer::Round>& last_relocalization() const { return last_round_; }

 private:
  std::vector<std::optional<Eigen::Vector2d>> FeatureVelocities(const CameraFrame& cam, double dt, FrameEstimate* est);
  FrameEstimate ProcessLaser(const SensorFrame& frame);
  // Resection (bearing_reloc_): after a camera update with bearings z.
  void Resect(const std::vector<BearingObservation>& z, FrameEstimate* est);
  void StartLaser(const OccupancyGrid& grid);

  PipelineOptions options_;
  std::optional<SemanticMcl> mcl_;  // kSemantic, kFused
  std::unique_ptr<LaserModel> fused_laser_;  // kFused: weighs mcl_'s particles by the scans
  std::optional<FloorPlan> plan_;             // kSemantic, kFused: the map bearing_reloc_ reads
  std::unique_ptr<BearingRelocalizer> bearing_reloc_;  // with resection.enabled
  std::unique_ptr<LaserMcl> laser_mcl_;  // kLaser
  std::unique_ptr<ModeVerifier> verifier_;  // kLaser, when laser_verifier.enabled
  std::unique_ptr<Relocalizer> relocalizer_;  // kLaser, with a predictor
  std::optional<Relocalizer::Round> last_round_;
  long rejected_relocalizer_modes_ = 0;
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
