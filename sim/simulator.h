// The live frame source: steps a scenario's trajectory and sensors and hands out
// SensorFrames (the pipeline's input) and, separately, the ground truth of each frame
// (the evaluator's). Frames are taken at the camera's times (k / rate), or at the
// laser's when there is no camera; each carries the IMU and odometry samples since the
// previous frame and the newest laser scan taken since then.
#pragma once

#include <memory>
#include <optional>

#include "core/dataset.h"
#include "core/messages.h"
#include "sim/motion/trajectory.h"
#include "sim/sensors/camera_model.h"
#include "sim/sensors/feature_model.h"
#include "sim/sensors/imu_model.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"
#include "sim/sensors/renderer.h"
#include "sim/world/collision_world.h"
#include "core/rng.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

class Simulator : public FrameSource {
 public:
  // produce: the streams to simulate, of those the scenario enables (sensors.*); the
  // others are left out of every frame and cost nothing. Each stream draws from its own
  // random stream, so a stream that is produced has the same values whichever others are.
  // The frame clock stays the scenario's (the camera's rate, else the laser's).
  explicit Simulator(const Scenario& scenario, const SensorStreams& produce = {});
  bool Next(SensorFrame* frame) override;

  // Ground truth of the frame Next() returned last.
  const GroundTruthPose& truth() const { return truth_; }
  // Also truth: the boxes visible from that frame's true pose, as the detector got them
  // before its noise (VisibleBoxes); nullptr when the frame simulated no detections.
  const std::vector<TrueBox>* visible_boxes() const { return visible_ ? &*visible_ : nullptr; }
  const Scenario& scenario() const { return scenario_; }
  const Trajectory& trajectory() const { return trajectory_; }
  const CollisionWorld& world() const { return world_; }
  DatasetMeta Meta() const;
  double frame_rate_hz() const { return frame_rate_; }
  // What the scenario enables and produce asked for.
  const SensorStreams& produced() const { return produced_; }

 private:
  const Scenario& scenario_;
  FloorPlan sensed_world_;  // SensedWorld(scenario): what the sensors see
  Trajectory trajectory_;
  CollisionWorld world_;
  std::optional<DetectionNoise> detection_noise_;
  std::optional<FeatureCamera> feature_camera_;
  std::optional<EquirectRenderer> renderer_;
  std::optional<ImuModel> imu_;
  std::optional<OdometryModel> odometry_;
  std::optional<LaserModel> laser_;
  SensorStreams produced_;
  double frame_rate_ = 0;
  int64_t frame_ = 0;
  int64_t imu_k_ = 0, odom_k_ = 0, laser_k_ = 0;
  double last_odom_t_ = 0;
  GroundTruthPose truth_;
  std::optional<std::vector<TrueBox>> visible_;
  // The faults: the first active at `time` of a type, or nullptr; their own random
  // streams, drawn from only while one is active (a run without faults is unchanged):
  // the camera's faults and the laser's apart, so that either sensor's values do not
  // depend on whether the other is simulated.
  const FaultSpec* ActiveFault(FaultSpec::Type type, double time) const;
  Rng fault_rng_, laser_fault_rng_;
};

}  // namespace semloc::sim
