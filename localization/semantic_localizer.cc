#include "localization/semantic_localizer.h"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "core/error.h"

namespace semloc {

bool SemanticLocalizer::Valid(const PipelineOptions& o, std::string* error, bool fuse_laser) {
  if (fuse_laser) {
    if (!o.LaserValid(error)) return false;
    if (o.laser_verifier.enabled) return ViolatedConstraint(error, "pipeline", "laser_verifier.enabled only with method laser");
  }
  if (!o.semantic.IsValid(error) || !o.tracker.IsValid(error) || !o.ransac.IsValid(error) || !o.resection.IsValid(error)) {
    return false;
  }
  if (o.feature_points && o.features != FeatureMethod::kSynthetic && !o.image_features.IsValid(error)) return false;
  return true;
}

LocalizerTraits SemanticLocalizer::Traits(const PipelineOptions& o, bool odometry_available, bool fuse_laser) {
  LocalizerTraits t;
  SensorStreams& s = t.consumed;
  s.laser = fuse_laser;
  s.features = o.feature_points && o.features == FeatureMethod::kSynthetic;
  s.images = o.feature_points && o.features != FeatureMethod::kSynthetic;
  s.odometry = o.use_odometry;
  s.imu = !(o.use_odometry && odometry_available);
  t.features = o.feature_points ? FeatureMethodName(o.features) : "none";
  t.feature_points = o.feature_points;
  t.description = !o.feature_points ? (fuse_laser ? "fused: raw boxes and laser scans" : "raw boxes (no feature points)")
                                    : (fuse_laser ? "fused: laser scans and boxes + " : "boxes + ") + t.features +
                                          " feature points (Kalman tracks)";
  if (fuse_laser) {
    t.why_no_bound = "the bound of both sensors together is not computed (method: fused)";
  } else {
    t.bound_model = "semantic";
  }
  return t;
}

namespace {
const PipelineOptions& Checked(const PipelineOptions& o, bool fuse_laser) {
  std::string error;
  if (!o.CommonValid(&error) || !SemanticLocalizer::Valid(o, &error, fuse_laser)) throw std::invalid_argument(error);
  return o;
}
}  // namespace

SemanticLocalizer::SemanticLocalizer(const FloorPlan& map, const PipelineOptions& options, bool fuse_laser)
    : options_(Checked(options, fuse_laser)),
      mcl_(map, options_.filter, options_.semantic),
      ransac_rng_(options.filter.seed, "ransac") {
  if (fuse_laser) {
    fused_laser_ = std::make_unique<LaserModel>(
        RasterizeFloorPlan(map, options_.laser_grid_resolution_m, options_.laser_height_m), options_.laser);
  }
  if (options_.feature_points && options_.features != FeatureMethod::kSynthetic) {
    image_tracker_ = std::make_unique<ImageFeatureTracker>(options_.features, options_.image_features);
  }
  if (options_.resection.enabled) {
    plan_ = map;
    bearing_reloc_ = std::make_unique<BearingRelocalizer>(*plan_, mcl_, options_.resection, options_.global_init);
  }
  if (options_.global_init) {
    mcl_.InitializeUniform();
  } else {
    mcl_.InitializeGaussian(options_.prior_x, options_.prior_y, options_.prior_theta, options_.prior_sigma_xy,
                            options_.prior_sigma_theta);
  }
}

std::vector<std::array<float, 3>> SemanticLocalizer::SampleParticles(int max_count) const {
  return SampleCloud(mcl_.x(), mcl_.y(), mcl_.weights(), max_count);
}

std::vector<std::optional<Eigen::Vector2d>> SemanticLocalizer::FeatureVelocities(const CameraFrame& cam, double dt,
                                                                        FrameEstimate* est) {
  std::vector<std::optional<Eigen::Vector2d>> vel(cam.detections.size());
  if (!previous_camera_ || dt <= 0) return vel;
  // Correspondences by id between consecutive frames.
  std::unordered_map<int64_t, const FeatureObservation*> prev;
  for (const FeatureObservation& f : previous_camera_->features) prev[f.id] = &f;
  std::vector<Eigen::Vector3d> f1, f2;
  std::vector<const FeatureObservation*> a, b;
  for (const FeatureObservation& f : cam.features) {
    auto it = prev.find(f.id);
    if (it == prev.end()) continue;
    f1.push_back(it->second->bearing);
    f2.push_back(f.bearing);
    a.push_back(it->second);
    b.push_back(&f);
  }
  est->correspondences = static_cast<int>(f1.size());
  RansacResult r;
  {
    ScopedStageTimer timer(&times_, "features_ransac");
    r = SphericalRansac(f1, f2, options_.ransac, &ransac_rng_);
  }
  est->inliers = r.inliers;
  if (!r.ok) return vel;
  ScopedStageTimer timer(&times_, "features_tag");
  const int W = cam.camera.width;
  for (size_t k = 0; k < cam.detections.size(); ++k) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    for (size_t i = 0; i < f1.size(); ++i) {
      if (!r.inlier[i] || !InsideBox(cam.detections[k], b[i]->u, b[i]->v, W)) continue;
      sum += Eigen::Vector2d(WrapPixels(b[i]->u - a[i]->u, W), b[i]->v - a[i]->v);
      ++n;
    }
    if (n > 0) vel[k] = sum / (n * dt);
  }
  return vel;
}

// At the first frame that resects (global initialisation) every particle is seeded around
// this frame's hypotheses and the frame's bearings weigh them. When the bearings later
// stop fitting, the cloud is resampled (its evidence kept as particle density, as
// augmented MCL's injection does) and lost_fraction of it is re-seeded, for the next
// frames to weigh -- unless the filter is localized at a pose that explains the bearings
// within confirm_nats of the strongest hypothesis: then they do not contradict it, and
// nothing moves.
void SemanticLocalizer::Resect(const std::vector<BearingObservation>& z, FrameEstimate* est) {
  if (!bearing_reloc_->ShouldSeed(mcl_.mean_bearing_likelihood())) return;
  ScopedStageTimer timer(&times_, "mcl_resection");
  const std::vector<PoseHypothesis> modes = bearing_reloc_->Hypotheses(z);
  if (modes.empty()) return;  // no three bearings resect: the next frame tries
  const ResectionOptions& r = options_.resection;
  const bool start = !bearing_reloc_->seeded_once();
  const PoseEstimate now = mcl_.Estimate();
  const auto confirms = [&] {
    std::vector<double> ll;
    for (const PoseHypothesis& m : modes) ll.push_back(mcl_.LogLikelihood(z, m.x, m.y, m.theta));
    return bearing_reloc_->Confirmed(now, mcl_.LogLikelihood(z, now.x, now.y, now.theta), modes, ll);
  };
  const bool confirmed = !start && now.localized && confirms();
  bearing_reloc_->Seeded(/*reseeded=*/!confirmed);
  if (confirmed) return;
  if (start) {
    mcl_.InitializeAround(modes, r.radius_m, r.half_angle_rad, 1.0);
    mcl_.Update(z);
  } else {
    mcl_.ResampleTo(mcl_.size());
    mcl_.InitializeAround(modes, r.radius_m, r.half_angle_rad, r.lost_fraction);
  }
  last_pose_.reset();  // the new guess may be the heavier mode: no hysteresis against it
  est->relocalized = true;
}

FrameEstimate SemanticLocalizer::Process(const SensorFrame& frame) {
  FrameEstimate est;
  est.t = frame.t;
  const double t_from = started_ ? last_t_ : (frame.imu.empty() ? frame.t : frame.imu.front().t);
  const double dt = started_ ? frame.t - last_t_ : 0.0;
  {
    ScopedStageTimer timer(&times_, "mcl_predict");
    if (options_.use_odometry && !frame.odom.empty()) {
      for (const OdomSample& o : frame.odom) {
        if (last_odom_) mcl_.PredictOdometry(*last_odom_, o);
        last_odom_ = o;
      }
    } else if (!frame.imu.empty() && started_) {
      mcl_.PredictImu(frame.imu, t_from, frame.t);
    }
  }
  started_ = true;
  last_t_ = frame.t;
  if (frame.camera) {
    CameraFrame cam = *frame.camera;
    if (image_tracker_) {
      cam.features.clear();
      if (!cam.image.empty()) cam.features = image_tracker_->Track(cam.image, cam.camera, &times_);
      est.keypoints = static_cast<int>(cam.features.size());
    }
    std::vector<BearingObservation> z;
    if (options_.feature_points) {
      if (!tracker_) tracker_.emplace(cam.camera, options_.tracker);
      const auto vel = FeatureVelocities(cam, dt, &est);
      {
        ScopedStageTimer timer(&times_, "tracker");
        tracker_->Step(frame.t, cam.detections, vel);
      }
      ScopedStageTimer timer(&times_, "bearing");
      for (const Track* tr : tracker_->Confirmed()) z.push_back({tr->class_name, cam.camera.BearingFromU(tr->x[0])});
    } else {
      ScopedStageTimer timer(&times_, "bearing");
      for (const Detection& d : cam.detections) z.push_back({d.class_name, BoxBearing(d, cam.camera)});
    }
    est.observations = static_cast<int>(z.size());
    bool updated;
    {
      ScopedStageTimer timer(&times_, "mcl_update");
      updated = mcl_.Update(z);
    }
    if (bearing_reloc_ && updated) Resect(z, &est);
    est.bearings = std::move(z);
    {
      ScopedStageTimer timer(&times_, "mcl_resample");
      mcl_.ResampleIfNeeded();
    }
    cam.image.release();  // only the features are needed from the previous frame
    previous_camera_ = std::move(cam);
  }
  if (fused_laser_ && frame.scan) {
    {
      ScopedStageTimer timer(&times_, "laser_update");
      est.scan_weighed = fused_laser_->Weigh(*frame.scan, mcl_.cloud(), /*channel=*/1);
    }
    if (est.scan_weighed) {
      ScopedStageTimer timer(&times_, "laser_resample");
      mcl_.ResampleIfNeeded();
    }
  }
  est.pose = last_pose_ ? mcl_.EstimateNear(*last_pose_) : mcl_.Estimate();
  last_pose_ = est.pose;
  return est;
}

}  // namespace semloc
