// The options and the per-frame estimate of semloc's localization methods
// (localization/localizer.h: the Localizer interface and the registry of methods).
// "semantic" is the pipeline of the seed (Pathak et al.): boxes -> bearings; feature
// correspondences (synthetic points, or AKAZE / ORB matched on the frame's image by
// ImageFeatureTracker) -> spherical RANSAC -> inliers tagged by box -> box velocities;
// per-box constant-velocity Kalman tracks; MCL on the floor plan with an IMU (or wheel
// odometry) motion model. With feature_points = false the raw boxes go straight to MCL
// (the seed's baseline, its ref. [13]). "laser" runs AMCL-style laser MCL
// (localization/laser/) on the map's occupancy grid (a map_server world's own grid, or
// the floor plan rasterised at the laser's height) with wheel odometry. "fused" runs the
// semantic pipeline and weighs the same particles by every laser scan too (LaserModel on
// the floor plan rasterised at the laser's height): one filter, both likelihoods, each
// tempered by its own options (semantic.fusion / smoothing_lambda,
// laser.independent_beams). A scenario's `method: fused` starts the bearings from fusion
// geometric, smoothing_lambda 0.3 and box_centre (bench/harness/options.cc;
// docs/scenario-format.md); these structs' own defaults are the semantic method's.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"
#include "localization/frontend/box_tracker.h"
#include "localization/frontend/image_features.h"
#include "localization/frontend/spherical_ransac.h"
#include "localization/laser/laser_mcl.h"
#include "localization/laser/mode_verifier.h"
#include "localization/laser/relocalizer.h"
#include "localization/mcl/bearing_resection.h"
#include "localization/mcl/semantic_mcl.h"

namespace semloc {

struct PipelineOptions {
  // The registered method to run (localization/localizer.h): "semantic", "laser",
  // "fused", or "plugin": the Localizer of a shared library (localization/plugin.h), with
  // its own options as JSON text.
  std::string method = "semantic";
  std::string plugin_library;
  std::string plugin_options = "{}";
  bool feature_points = true;
  // Where feature points come from: the frame's synthetic points, or AKAZE / ORB on the
  // frame's image (a frame without an image then has no feature points).
  FeatureMethod features = FeatureMethod::kSynthetic;
  ImageFeatureOptions image_features;
  bool use_odometry = true;  // wheel odometry drives the motion model when present
  bool global_init = true;   // uniform over the free space; else the prior below
  double prior_x = 0, prior_y = 0, prior_theta = 0, prior_sigma_xy = 0.5, prior_sigma_theta = 0.2;
  FilterOptions filter;          // the particle filter, either method
  SemanticMclOptions semantic;   // semantic, fused: the bearing and IMU models
  LaserMclOptions laser;         // laser, fused: the likelihood field
  ModeVerifierOptions laser_verifier;  // laser: off unless enabled
  double laser_height_m = 0.3;         // laser, fused: the scan plane the floor plan is cut at
  double laser_grid_resolution_m = 0.05;  // laser, fused: cells of the rasterised floor plan
  // laser: global relocalization (localization/laser/relocalizer.h); none without a
  // predictor. The harness plugs Relocation-Net in, so this library never links torch.
  Relocalizer::Predictor relocalizer_predictor;
  RelocalizerOptions relocalizer;
  TrackerOptions tracker;
  RansacOptions ransac;
  // semantic, fused: camera-only global relocalization by bearing resection, off
  // unless enabled (localization/mcl/bearing_resection.h).
  ResectionOptions resection;

  // The method is registered; CommonValid; the method's own checks (LocalizerEntry::valid).
  bool IsValid(std::string* error) const;
  // What every method reads: the filter's IsValid and the prior's fields.
  bool CommonValid(std::string* error) const;
  // What the methods that weigh scans read: the laser model and the floor plan's cut.
  bool LaserValid(std::string* error) const;
};

struct FrameEstimate {
  double t = 0;
  PoseEstimate pose;
  int observations = 0;     // bearings given to MCL this frame (laser: 1 for a scan weighed)
  bool scan_weighed = false;  // laser, fused: a scan with a valid beam weighed the particles
  int keypoints = 0;        // image modes: keypoints kept this frame
  int correspondences = 0;  // feature pairs into RANSAC
  int inliers = 0;
  bool relocalized = false;  // particles re-seeded around a relocalizer's guesses (laser: Relocation-Net; semantic: resection)
  std::vector<BearingObservation> bearings;  // semantic: what MCL weighed this frame
};

}  // namespace semloc
