#include "localization/laser_localizer.h"

#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace semloc {

bool LaserLocalizer::Valid(const PipelineOptions& o, std::string* error) {
  return o.LaserValid(error) && o.laser_verifier.IsValid(error) && o.relocalizer.IsValid(error);
}

LocalizerTraits LaserLocalizer::Traits(const PipelineOptions&) {
  LocalizerTraits t;
  t.consumed.detections = t.consumed.features = t.consumed.images = t.consumed.imu = false;
  t.features = "laser";
  t.description = "laser MCL (likelihood field) with wheel odometry";
  t.bound_model = "laser";
  return t;
}

namespace {
const PipelineOptions& Checked(const PipelineOptions& o) {
  std::string error;
  if (!o.CommonValid(&error) || !LaserLocalizer::Valid(o, &error)) throw std::invalid_argument(error);
  return o;
}
}  // namespace

LaserLocalizer::LaserLocalizer(const FloorPlan& map, const PipelineOptions& options)
    : LaserLocalizer(RasterizeFloorPlan(map, Checked(options).laser_grid_resolution_m, options.laser_height_m), options) {}

LaserLocalizer::LaserLocalizer(const OccupancyGrid& grid, const PipelineOptions& options) : options_(Checked(options)) {
  mcl_ = std::make_unique<LaserMcl>(grid, options_.filter, options_.laser);
  if (options_.laser_verifier.enabled) verifier_ = std::make_unique<ModeVerifier>(*mcl_, options_.laser_verifier);
  if (options_.relocalizer_predictor) {  // a prior needs no start-up round
    relocalizer_ = std::make_unique<Relocalizer>(options_.relocalizer_predictor, options_.relocalizer,
                                                 /*start_round=*/options_.global_init);
  }
  if (options_.global_init) {
    mcl_->InitializeUniform();
  } else {
    mcl_->InitializeAround(options_.prior_x, options_.prior_y, options_.prior_theta, options_.prior_sigma_xy,
                           options_.prior_sigma_theta);
  }
}

std::vector<std::array<float, 3>> LaserLocalizer::SampleParticles(int max_count) const {
  return SampleCloud(mcl_->x(), mcl_->y(), mcl_->weights(), max_count);
}

FrameEstimate LaserLocalizer::Process(const SensorFrame& frame) {
  FrameEstimate est;
  est.t = frame.t;
  {
    ScopedStageTimer timer(&times_, "laser_predict");
    for (const OdomSample& o : frame.odom) {
      if (last_odom_) mcl_->PredictOdometry(*last_odom_, o);
      last_odom_ = o;
    }
  }
  if (frame.scan) {
    bool updated;
    {
      ScopedStageTimer timer(&times_, "laser_update");
      updated = mcl_->Update(*frame.scan);
    }
    if (updated) {
      est.observations = 1;
      est.scan_weighed = true;
      {
        ScopedStageTimer timer(&times_, "laser_resample");
        mcl_->ResampleIfNeeded();
      }
      if (verifier_ && last_odom_) {
        ScopedStageTimer timer(&times_, "laser_verify");
        if (verifier_->Observe(*frame.scan, *last_odom_, mcl_.get())) last_pose_.reset();
      }
      if (relocalizer_ && last_odom_) {
        std::optional<Relocalizer::Round> round;
        {
          ScopedStageTimer timer(&times_, "laser_relocalize");
          round = relocalizer_->Observe(*frame.scan, *last_odom_, mcl_->mean_beam_likelihood());
        }
        if (round) {
          // A guess that is not a number or not in the map's free space is no seed.
          const OccupancyGrid& grid = mcl_->grid();
          std::vector<PoseHypothesis> kept;
          for (const PoseHypothesis& m : round->modes) {
            int cx = 0, cy = 0;
            const bool finite = std::isfinite(m.x) && std::isfinite(m.y) && std::isfinite(m.theta) && std::isfinite(m.weight);
            if (finite && grid.CellOf(m.x, m.y, &cx, &cy) && grid.at(cx, cy) == OccupancyGrid::kFree) {
              kept.push_back(m);
            } else {
              ++rejected_relocalizer_modes_;
            }
          }
          round->modes = std::move(kept);
          if (!round->modes.empty()) {
            const RelocalizerOptions& r = options_.relocalizer;
            mcl_->InitializeAround(round->modes, r.radius_m, r.half_angle_rad, round->first ? 1.0 : r.lost_fraction);
            last_pose_.reset();  // the new guess may be the heavier mode: no hysteresis against it
            if (verifier_) verifier_->Reset();
            est.relocalized = true;
          }
          last_round_ = std::move(round);
        }
      }
    }
  }
  est.pose = last_pose_ ? mcl_->EstimateNear(*last_pose_) : mcl_->Estimate();
  last_pose_ = est.pose;
  return est;
}

}  // namespace semloc
