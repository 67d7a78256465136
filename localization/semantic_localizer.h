// The "semantic" and "fused" methods (localization/pipeline.h says what each stage does):
// boxes -> bearings (tracked by features, or raw) -> semantic MCL on the floor plan,
// optionally relocalized by bearing resection, and for "fused" the same particles also
// weighed by every laser scan.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/rng.h"
#include "localization/localizer.h"

namespace semloc {

class SemanticLocalizer final : public Localizer {
 public:
  // fuse_laser: weigh the particles by each scan too (LaserModel on the floor plan
  // rasterised at options.laser_height_m). options checked (CheckedOptions).
  SemanticLocalizer(const FloorPlan& map, const PipelineOptions& options, bool fuse_laser);
  // Parts refer to each other (the resection relocalizer to the filter and map): fixed in place.
  SemanticLocalizer(const SemanticLocalizer&) = delete;
  SemanticLocalizer& operator=(const SemanticLocalizer&) = delete;

  FrameEstimate Process(const SensorFrame& frame) override;
  const StageTimes& times() const override { return times_; }
  std::vector<std::array<float, 3>> SampleParticles(int max_count) const override;
  const SemanticMcl& filter() const { return mcl_; }

  static LocalizerTraits Traits(const PipelineOptions& options, bool odometry_available, bool fuse_laser);
  // The checks of the parts this method reads (laser ones too when fuse_laser).
  static bool Valid(const PipelineOptions& options, std::string* error, bool fuse_laser);

 private:
  std::vector<std::optional<Eigen::Vector2d>> FeatureVelocities(const CameraFrame& cam, double dt, FrameEstimate* est);
  // Resection (bearing_reloc_): after a camera update with bearings z.
  void Resect(const std::vector<BearingObservation>& z, FrameEstimate* est);

  PipelineOptions options_;
  SemanticMcl mcl_;
  std::unique_ptr<LaserModel> fused_laser_;  // fuse_laser: weighs mcl_'s particles by the scans
  std::optional<FloorPlan> plan_;             // the map bearing_reloc_ reads
  std::unique_ptr<BearingRelocalizer> bearing_reloc_;  // with resection.enabled
  std::optional<PoseEstimate> last_pose_;  // reported last (the filter's EstimateNear)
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
