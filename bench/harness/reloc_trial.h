// One relocation trial (internal to `semloc reloc eval` and `replay`): a scene's scans
// and odometry fed to semloc run's laser pipeline from nothing, for each method of the
// seed-2 protocol, and the outcome scored against the truth.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "bench/harness/reloc_scene.h"
#include "core/messages.h"
#include "localization/laser_localizer.h"
#include "localization/semantic_localizer.h"
#include "localization/reloc/relocation_net.h"
#include "sim/relocation_data.h"

namespace semloc::harness {

// The protocol's methods. In camera scenes (Scene::camera) the relocalizer kReloNet is
// bearing resection instead, and there is no kOracle (resection needs no model).
enum Method { kGlobal = 0, kAugmented = 1, kReloNet = 2, kOracle = 3, kMethods = 4 };
inline constexpr int kCameraMethods = 3;
const char* MethodName(int m, bool camera = false);

struct TrialOutcome {
  bool success = false;
  double converged_s = NAN;  // from the trial's start; NaN when it never held to the end
  PoseEstimate last;         // the estimate at the trial's last scan
  bool ended_within = false;  // a failure that ended within the bound, but not for the last second
  bool wrong_scene = false;   // Relo-Net classified the trial's scans as another scene's
  // A failure elsewhere: how much better the truth explains the trial's scans than the
  // place the filter ended at (TruthAdvantage).
  double truth_advantage = NAN;
};

struct TrialInput {
  const std::vector<LaserScan>& scans;
  const std::vector<OdomSample>& odom;
  const std::vector<Eigen::Vector3d>& truth;
  double rate_hz;
};

struct MethodSettings {
  int particles;
  int initial_particles;  // at the first scan after each initialisation (0: particles)
  double radius_m, half_angle_rad;
  double min_mode_weight;
  int queries;  // CNN queries, 1 s apart
  uint64_t seed;
};

// What the CNN alone did at the trials' first scans.
struct CnnStats {
  std::vector<double> position_m, heading_rad, inference_ms;
  int scene_right = 0, scene_total = 0;  // the first query's class
  int seeded = 0;  // trials in the right scene by all queries' classes together: seeded
  // The truth inside the seeding window of the strongest mode / of some seeded mode.
  int strongest_covers = 0, some_covers = 0;
  int some_covers_position = 0;  // within the radius, whatever the heading
  int modes_seeded = 0;
};

// Adds one trial's figures to *total (vectors appended, counts summed).
void MergeCnnStats(const CnnStats& one, CnnStats* total);

// Trial `trial` at a site of `sc` (stream: its RNG stream name): rotating in place at
// 0.5 rad/s (clockwise on odd trials) from a random heading for trial_s seconds, the
// scenario's laser and odometry noise.
sim::ScanSequence SiteTrial(const Scene& sc, const Eigen::Vector2d& site, int trial, uint64_t seed,
                            const std::string& stream, double trial_s);

// Runs the laser pipeline (the one `semloc run` runs) over a trial's scans from scan
// `start`. Success: within 0.5 m and 10 degrees for the last second.
TrialOutcome RunTrial(LaserLocalizer* localizer, const TrialInput& in, size_t start);

// A camera scene's trial: the frames semloc run's simulator makes of the scenario's
// world and sensors (the streams its pipeline reads) while the camera turns in place at
// `site` from a random heading -- one quintic turn of 0.5 rad/s on average over trial_s
// (peak 0.94 rad/s; clockwise on odd trials), no gait, no kidnaps, no faults -- and the
// truth of each frame.
struct CameraTrial {
  std::vector<SensorFrame> frames;
  std::vector<Eigen::Vector3d> truth;  // x, y, yaw of each frame
  double rate_hz = 0;
};
CameraTrial SimulateCameraTrial(const Scene& sc, const Eigen::Vector2d& site, int trial, uint64_t seed,
                                const std::string& stream, double trial_s);
// One camera trial of method m (kGlobal, kAugmented, or kReloNet: resection + MCL), the
// semantic pipeline from nothing; scored as RunTrial scores, the failures by the filter's
// own bearing log-likelihood along the true motion.
TrialOutcome RunCameraMethod(Method m, const Scene& sc, const CameraTrial& in, const MethodSettings& ms,
                             const std::string& stream);

// The pipeline options of method m for a trial (the scene's, with the protocol's
// particles, seed, augmented MCL and relocalizer: in a camera scene, resection for
// kReloNet and for no other method) -- what RunMethod runs; predictor: the
// CNN, for kReloNet. net: the model; only kReloNet and kOracle read it (null for the others).
PipelineOptions MethodOptions(Method m, const Scene& sc, int scene_index, const TrialInput& in,
                              const RelocationNet* net, const MethodSettings& ms, const std::string& stream);

// One trial of one method; the pipeline sees the scans, odometry and nothing else
// (truth only scores it).
TrialOutcome RunMethod(Method m, const Scene& sc, int scene_index, const TrialInput& in, const RelocationNet* net,
                       const MethodSettings& ms, const std::string& stream, CnnStats* cnn);

// A failed trial by what its scans say: [0] late, [1] at a look-alike, [2] ruled out.
void CountFailure(const TrialOutcome& r, std::array<int, 3>* failed);

}  // namespace semloc::harness
