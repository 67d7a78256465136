// The "laser" method: AMCL-style laser MCL (localization/laser/laser_mcl.h) with wheel
// odometry on an occupancy grid, optionally checked by the mode verifier and relocalized
// by a relocalizer's guesses (Relocation-Net, plugged in by the harness).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/occupancy_grid.h"
#include "localization/localizer.h"

namespace semloc {

class LaserLocalizer final : public Localizer {
 public:
  // On a given grid (a map_server world's own); options checked (CheckedOptions).
  LaserLocalizer(const OccupancyGrid& grid, const PipelineOptions& options);
  // On the floor plan rasterised at options.laser_height_m.
  LaserLocalizer(const FloorPlan& map, const PipelineOptions& options);
  LaserLocalizer(const LaserLocalizer&) = delete;
  LaserLocalizer& operator=(const LaserLocalizer&) = delete;

  FrameEstimate Process(const SensorFrame& frame) override;
  const StageTimes& times() const override { return times_; }
  std::vector<std::array<float, 3>> SampleParticles(int max_count) const override;
  long rejected_relocalizer_modes() const override { return rejected_relocalizer_modes_; }

  const LaserMcl& filter() const { return *mcl_; }
  // With a relocalizer: the round of queries finished last.
  const std::optional<Relocalizer::Round>& last_relocalization() const { return last_round_; }

  static LocalizerTraits Traits(const PipelineOptions& options);
  static bool Valid(const PipelineOptions& options, std::string* error);

 private:
  PipelineOptions options_;
  std::unique_ptr<LaserMcl> mcl_;
  std::unique_ptr<ModeVerifier> verifier_;    // when laser_verifier.enabled
  std::unique_ptr<Relocalizer> relocalizer_;  // with a predictor
  std::optional<Relocalizer::Round> last_round_;
  long rejected_relocalizer_modes_ = 0;
  std::optional<PoseEstimate> last_pose_;  // reported last (the filter's EstimateNear)
  std::optional<OdomSample> last_odom_;
  StageTimes times_;
};

}  // namespace semloc
