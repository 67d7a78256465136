#include "bench/harness/commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "bench/harness/evaluator.h"
#include "bench/harness/memory_estimate.h"
#include "bench/harness/metrics.h"
#include "bench/harness/options.h"
#include "bench/harness/pcrlb.h"
#include "bench/harness/plot.h"
#include "bench/harness/progress.h"
#include "bench/harness/provenance.h"
#include "bench/harness/run.h"
#include "bench/harness/statistics.h"
#include "core/dataset.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "core/read_ahead.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "localization/localizer.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"

namespace semloc::harness {
namespace fs = std::filesystem;

int RunSimCommand(const SimArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  sim::Scenario scenario = sim::LoadScenario(args.scenario, args.overrides);
  if (args.images && !scenario.sensors.camera.enabled) {
    throw InputError(scenario.file, 0, "--images: the scenario has no camera (sensors.camera)");
  }
  scenario.sensors.images.enabled = args.images;
  WarnIfOverBudget("semloc sim " + args.scenario, EstimateSimMemory(scenario, args.format));
  sim::Simulator simulator(scenario);
  // Everything goes into OUTPUT.partial/ (sensors.bin and images as they are made) and
  // becomes OUTPUT at the end: a failed run leaves an existing OUTPUT as it was.
  StagedDirectory out(args.output_dir);
  DatasetMeta meta = simulator.Meta();
  meta.storage = args.format;
  DatasetWriter writer(meta, scenario.world, out.path());
  const fs::path image_dir = fs::path(out.path()) / "images";
  if (args.images) {
    std::error_code ec;
    fs::create_directories(image_dir, ec);
    if (ec) throw InputError(image_dir.string(), 0, "cannot create image directory: " + ec.message());
  }
  const long boxes_frame = static_cast<long>(scenario.duration_s * simulator.frame_rate_hz() / 2);
  for (const KidnapEvent& e : simulator.trajectory().kidnaps()) writer.AddEvent(e);
  SensorFrame frame;
  long frames = 0, detections = 0, features = 0, imu = 0, odom = 0, scans = 0;
  Track truth{"ground truth", {}, {0, 90, 200}};
  Progress progress("semloc sim", static_cast<long>(scenario.duration_s * simulator.frame_rate_hz()), "frames",
                    args.quiet);
  while (simulator.Next(&frame)) {
    ThrowIfInterrupted();  // the staging directory goes with the unwinding
    progress.Advance();
    writer.Add(frame, simulator.truth());
    ++frames;
    imu += static_cast<long>(frame.imu.size());
    odom += static_cast<long>(frame.odom.size());
    scans += frame.scan ? 1 : 0;
    if (frame.camera) {
      detections += static_cast<long>(frame.camera->detections.size());
      features += static_cast<long>(frame.camera->features.size());
      if (args.images) {
        WriteImagePng(DatasetImagePath(out.path(), frame.index), frame.camera->image);
        if (frame.index == boxes_frame) {
          WriteDetectionsPng((fs::path(out.path()) / "detections.png").string(), *frame.camera);
        }
      }
    }
    truth.xy.push_back(simulator.truth().position.head<2>());
  }
  progress.Finish();
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  writer.Finish();
  WriteFloorPlanPng((fs::path(out.path()) / "floorplan.png").string(), scenario.world, {truth},
                    scenario.name + " (" + std::to_string(scenario.world.objects.size()) + " objects)");
  out.Commit();
  if (!args.quiet) {
    std::printf("semloc sim: %s, seed %llu, %.1f s simulated in %.2f s\n", scenario.name.c_str(),
                static_cast<unsigned long long>(scenario.seed), scenario.duration_s, sim_s);
    std::printf("  frames %ld (%.1f Hz)  detections %ld (%.2f / frame)  features %ld (%.1f / frame)\n", frames,
                simulator.frame_rate_hz(), detections, frames ? double(detections) / frames : 0.0, features,
                frames ? double(features) / frames : 0.0);
    std::printf("  imu samples %ld  odometry samples %ld  laser scans %ld  kidnaps %zu\n", imu, odom, scans,
                simulator.trajectory().kidnaps().size());
    std::printf("  wrote %s/ (docs/dataset-format.md; sensor streams as %s) and %s/floorplan.png\n",
                args.output_dir.c_str(), args.format == DatasetMeta::Storage::kBinary ? "sensors.bin" : "CSV",
                args.output_dir.c_str());
    if (args.images) {
      std::printf("  images %ld (%dx%d) in %s/, frame %ld with its boxes in %s/detections.png\n", frames,
                  scenario.sensors.images.width, scenario.sensors.images.height,
                  (fs::path(args.output_dir) / "images").c_str(), boxes_frame,
                  args.output_dir.c_str());
    }
  }
  return 0;
}

namespace {

struct RunResult {
  std::string scenario;
  uint64_t seed = 0;
  FloorPlan map;
  std::vector<GroundTruthPose> truth;
  std::vector<FrameEstimate> estimates;
  std::vector<KidnapEvent> kidnaps;
  Evaluation eval;
  StageTimes times;
  double duration_s = 0, pipeline_s = 0, total_s = 0;
  long glitches = 0;
  std::vector<std::pair<std::string, long>> glitch_list;
  double observations_per_frame = 0;
  std::string method;    // the registered method's name: "semantic", "laser", "fused"
  std::string features;  // "none" (raw boxes), "synthetic", "akaze", "orb"; "laser" (laser MCL); a plugin's
  bool feature_points = false;
  std::string description;  // of the method, for the summary
  double keypoints_per_frame = 0, correspondences_per_frame = 0, inlier_ratio = 0;
  std::vector<double> relocalizations;  // times the laser relocalizer re-seeded the filter
  std::string scenario_as_run;           // scenario.yaml
  bool has_truth = true;                 // false: a recording without ground truth, nothing scored
  bool replay = false;                   // of a recorded dataset
  long rejected_modes = 0;               // relocalizer guesses not finite or not in free space
  std::vector<std::pair<sim::FaultSpec, FaultFigures>> faults;  // a live run's faults: (scenario faults:)
  std::optional<VideoRecorder> video;    // when a video or a particle dump was asked for
  // A live run: the streams simulated, and those the scenario enables that were left out
  // because nothing reads them ("" when none was).
  std::string simulated, left_out;
  // The posterior Cramér-Rao bound per frame (bench/harness/pcrlb.h), or why there is none.
  std::vector<PcrlbFrame> pcrlb;
  std::string pcrlb_unsupported, pcrlb_model;
};

// What the video shows of a frame: the filter's state after it, and what it weighed.
VideoFrameData VideoFrameOf(const SensorFrame& frame, const FrameEstimate& e, const GroundTruthPose& truth,
                            const Localizer& localizer, bool draws_scan, int particles) {
  VideoFrameData v;
  v.t = e.t;
  v.truth = {truth.position.x(), truth.position.y(), truth.yaw};
  v.estimate = {e.pose.x, e.pose.y, e.pose.theta};
  v.covariance = e.pose.covariance.topLeftCorner<2, 2>();
  v.localized = e.pose.localized;
  v.error_m = std::hypot(e.pose.x - truth.position.x(), e.pose.y - truth.position.y());
  v.mode_mass = e.pose.mode_mass;
  v.particles = localizer.SampleParticles(particles);
  for (const BearingObservation& b : e.bearings) v.bearings.emplace_back(b.class_name, static_cast<float>(b.bearing_rad));
  if (frame.scan && draws_scan) {
    const LaserScan& s = *frame.scan;
    for (size_t i = 0; i < s.ranges.size(); ++i) {
      const double r = s.ranges[i];
      if (!std::isfinite(r) || r < s.range_min || r >= s.range_max) continue;
      const double a = s.mount_yaw + s.angle_min + static_cast<double>(i) * s.angle_increment;
      v.scan.emplace_back(static_cast<float>(s.mount_x + r * std::cos(a)), static_cast<float>(s.mount_y + r * std::sin(a)));
    }
  }
  if (frame.camera) v.camera = &*frame.camera;
  return v;
}

// A live run simulates only what the pipeline reads (and, for a video, the camera's
// boxes and images, which its inset shows), of what the scenario enables.
SensorStreams StreamsToSimulate(const sim::Scenario& scenario, const LocalizerTraits& traits, bool video) {
  SensorStreams consumed = traits.consumed;
  if (video) consumed.detections = consumed.images = true;
  return sim::EnabledStreams(scenario).And(consumed);
}

// The evaluator on a method's estimates (their covariances for the NEES when
// with_covariance).
Evaluation EvaluateEstimates(const std::vector<GroundTruthPose>& truth, const std::vector<FrameEstimate>& estimates,
                             const std::vector<KidnapEvent>& kidnaps, bool with_covariance) {
  std::vector<Eigen::Vector3d> est;
  std::vector<Eigen::Matrix3d> covariances;
  std::vector<bool> localized;
  for (const FrameEstimate& e : estimates) {
    est.emplace_back(e.pose.x, e.pose.y, e.pose.theta);
    if (with_covariance) covariances.push_back(e.pose.covariance);
    localized.push_back(e.pose.localized);
  }
  return Evaluate(truth, est, kidnaps, covariances, localized);
}

// A replay reads the sensors, the trajectory and the faults from the recording: the
// scenario keys set for them on the command line do nothing, and are listed.
void WarnOfIgnoredKeys(const sim::Scenario& scenario, const std::string& dataset) {
  if (!scenario.overridden) return;
  std::string ignored;
  for (const std::string& key : *scenario.overridden) {
    for (const char* prefix : {"duration", "sensors", "trajectory", "faults"}) {
      const std::string p(prefix);
      if (key == p || key.rfind(p + ".", 0) == 0) ignored += (ignored.empty() ? "" : ", ") + key;
    }
  }
  if (!ignored.empty()) {
    std::fprintf(stderr, "warning: %s: a replay takes its sensors, trajectory and faults from the recording; these "
                 "--set keys do nothing: %s\n", dataset.c_str(), ignored.c_str());
  }
}

// progress: advanced frame by frame (sized here) when given; video: record the frames
// for a video or a particle dump.
// external: run that method instead of the one options name.
RunResult RunOnce(const sim::Scenario& scenario, const PipelineOptions& options, const std::string& dataset,
                  bool strict = false, Progress* progress = nullptr, const VideoOptions* video = nullptr,
                  bool simulate_all = false, bool read_ahead = true, const ExternalMethod* external = nullptr) {
  RunResult r;
  // The streams the method reads (the simulator simulates only those), what it localizes
  // from, and whether the bound's noise model is its own.
  const LocalizerTraits traits = external ? external->traits : TraitsOf(options, scenario.sensors.odometry.enabled);
  const auto start = std::chrono::steady_clock::now();
  std::optional<sim::Simulator> simulator;
  std::optional<DatasetReader> reader;
  FrameSource* source;
  if (dataset.empty()) {
    simulator.emplace(scenario, simulate_all ? SensorStreams{} : StreamsToSimulate(scenario, traits, video != nullptr));
    source = &*simulator;
    r.simulated = simulator->produced().Describe();
    const SensorStreams left_out = sim::EnabledStreams(scenario).Without(simulator->produced());
    if (left_out.Any()) r.left_out = left_out.Describe();
    if (progress) progress->SetTotal(static_cast<long>(scenario.duration_s * simulator->frame_rate_hz()));
    r.map = scenario.world;
    r.kidnaps = simulator->trajectory().kidnaps();
    r.scenario = scenario.name;
    r.seed = scenario.seed;
  } else {
    // Only the streams the method reads: a recording may leave out the others' files.
    reader.emplace(dataset, ReadOptions{.strict = strict, .streams = traits.consumed});
    if (options.feature_points && options.features != FeatureMethod::kSynthetic && !reader->meta().images) {
      throw InputError(dataset + "/meta.json", 0,
                       std::string("localization.features: ") + FeatureMethodName(options.features) +
                           " needs images, and this dataset has none (record it with semloc sim --images)");
    }
    source = &*reader;
    r.map = reader->map();
    // An imported recording (semloc import carmen | rosbag) carries no prior map, and a
    // recording of a map_server world keeps only its traced boundaries in map.json, not
    // the grid the laser localizes in: then localize in the scenario's world.
    if ((r.map.walls.empty() && r.map.objects.empty()) || scenario.world.grid) r.map = scenario.world;
    // A recording without ground truth (no groundtruth.tum, or an empty one) is run and
    // its estimates written; nothing is scored.
    if (PathExists(fs::path(dataset) / "groundtruth.tum")) r.truth = ReadGroundTruth(dataset);
    r.has_truth = !r.truth.empty();
    r.replay = true;
    WarnOfIgnoredKeys(scenario, dataset);
    r.kidnaps = ReadEvents(dataset);
    r.scenario = reader->meta().scenario;
    r.seed = reader->meta().seed;
  }
  r.scenario_as_run = scenario.as_run;
  std::unique_ptr<Localizer> owned;
  Localizer* const localizer = external ? external->localizer : (owned = MakeLocalizer(r.map, options)).get();
  if (video) r.video.emplace(r.map, *video, r.scenario);
  r.method = external ? external->name : options.method;
  r.features = traits.features;
  r.feature_points = traits.feature_points;
  r.description = traits.description;
  // The Cramér-Rao bound (bench/harness/pcrlb.h), where it applies to this run.
  const bool odometry_used = traits.consumed.odometry && scenario.sensors.odometry.enabled;
  r.pcrlb_unsupported = traits.bound_model.empty()
                            ? traits.why_no_bound
                            : PcrlbUnsupported(scenario, traits.bound_model == "semantic", odometry_used);
  // The bound follows the scenario's own walk: a recording of another (an imported log)
  // has none.
  if (reader && (reader->meta().scenario != scenario.name || reader->meta().seed != scenario.seed)) {
    r.pcrlb_unsupported = "the recording is not this scenario's simulation (its meta.json names " +
                          reader->meta().scenario + ", seed " + std::to_string(reader->meta().seed) + ")";
  }
  std::unique_ptr<PcrlbTracker> pcrlb;
  if (r.pcrlb_unsupported.empty() && traits.bound_model == "laser") {
    r.pcrlb_model = "laser, odometry motion model";
    pcrlb = MakeLaserPcrlb(scenario);
  } else if (r.pcrlb_unsupported.empty()) {
    r.pcrlb_model = std::string("semantic, ") + (odometry_used ? "odometry" : "IMU") + " motion model";
    pcrlb = MakeSemanticPcrlb(scenario, odometry_used ? PcrlbMotion::kOdometry : PcrlbMotion::kImu);
  }
  // A live run's truth, frame by frame, with the bound stepped to its time: on the
  // source's thread with read-ahead, whose spare time then computes the bound.
  const std::function<GroundTruthPose()> truth_of = [&] {
    GroundTruthPose g = simulator->truth();
    if (pcrlb) r.pcrlb.push_back(pcrlb->Step(g.t, simulator->visible_boxes()));
    return g;
  };
  // The source runs a few frames ahead on a thread of its own (core/read_ahead.h): the
  // simulator or the dataset reader on one core, the pipeline on another.
  std::optional<ReadAhead> ahead;
  if (read_ahead) {
    ahead.emplace(source, simulator ? truth_of : std::function<GroundTruthPose()>());
    source = &*ahead;
  }
  SensorFrame frame;
  double pipeline_s = 0, obs = 0, keypoints = 0, correspondences = 0, inliers = 0;
  while (source->Next(&frame)) {
    ThrowIfInterrupted();
    if (progress) progress->Advance();
    const auto t0 = std::chrono::steady_clock::now();
    r.estimates.push_back(localizer->Process(frame));
    pipeline_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const FrameEstimate& e = r.estimates.back();
    obs += e.observations;
    keypoints += e.keypoints;
    correspondences += e.correspondences;
    inliers += e.inliers;
    if (e.relocalized) r.relocalizations.push_back(e.t);
    if (simulator) r.truth.push_back(ahead ? ahead->truth() : truth_of());
    if (r.video && r.estimates.size() <= r.truth.size()) {
      r.video->Add(VideoFrameOf(frame, e, r.truth[r.estimates.size() - 1], *localizer, traits.consumed.laser,
                                video->particles));
    }
  }
  if (reader) {
    for (const auto& [k, v] : reader->glitches().skipped) r.glitch_list.emplace_back(k, v);
    r.glitches = reader->glitches().Total();
  }
  if (r.has_truth) {
    if (r.truth.size() != r.estimates.size()) {
      throw InputError(dataset + "/groundtruth.tum", 0,
                       "has " + std::to_string(r.truth.size()) + " poses for " + std::to_string(r.estimates.size()) +
                           " frames");
    }
    r.eval = EvaluateEstimates(r.truth, r.estimates, r.kidnaps, /*with_covariance=*/true);
    // A replayed recording's bound, from its frames' times (a live run's was stepped frame
    // by frame above).
    if (pcrlb && r.pcrlb.empty()) {
      for (const double t : r.eval.t) r.pcrlb.push_back(pcrlb->Step(t, nullptr));
    }
    if (simulator) {
      for (const sim::FaultSpec& f : scenario.faults) r.faults.emplace_back(f, EvaluateFault(r.eval, f.t, f.t + f.duration_s));
    }
  } else {
    r.pcrlb_unsupported = "the recording has no ground truth";
  }
  r.times = localizer->times();
  r.rejected_modes = localizer->rejected_relocalizer_modes();
  r.duration_s = !r.truth.empty()       ? r.truth.back().t - r.truth.front().t
                 : !r.estimates.empty() ? r.estimates.back().t - r.estimates.front().t
                                        : 0;
  r.pipeline_s = pipeline_s;
  r.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double frames = std::max<double>(1, r.estimates.size());
  r.observations_per_frame = obs / frames;
  r.keypoints_per_frame = keypoints / frames;
  r.correspondences_per_frame = correspondences / frames;
  r.inlier_ratio = correspondences > 0 ? inliers / correspondences : 0;
  return r;
}

// null fields when no frame counted (a run that never converged has no error "after
// convergence": not a zero one).
nlohmann::json StatsJson(const ErrorStats& s, bool p95) {
  auto v = [&](double x) { return s.count > 0 ? nlohmann::json(x) : nlohmann::json(); };
  nlohmann::json j = {{"mean", v(s.mean)}, {"std", v(s.std)}, {"rmse", v(s.rmse)}, {"frames", s.count}};
  if (p95) j["p95"] = v(s.p95), j["max"] = v(s.max);
  return j;
}

nlohmann::json MetricsJson(const RunResult& r) {
  nlohmann::json j;
  j["schema_version"] = kSchemaVersion;  // docs/metrics.md
  j["semloc"] = ProvenanceJson();        // what made this file
  j["scenario"] = r.scenario;
  j["seed"] = r.seed;
  j["frames"] = r.estimates.size();
  j["feature_points"] = r.feature_points;
  j["method"] = r.method;
  j["features"] = r.features;
  j["position_error_m"] = StatsJson(r.eval.position, true);
  j["orientation_error_rad"] = StatsJson(r.eval.orientation, true);
  j["whole_run"] = {{"position_error_m", StatsJson(r.eval.position_all, true)},
                    {"orientation_error_rad", StatsJson(r.eval.orientation_all, true)}};
  j["convergence_time_s"] = r.eval.convergence_time_s ? nlohmann::json(*r.eval.convergence_time_s) : nlohmann::json();
  j["lost_frames"] = r.eval.lost_frames;
  j["frames_over_1m"] = r.eval.frames_over_1m;
  j["whole_run"]["lost_frames"] = r.eval.lost_frames_all;
  j["ground_truth"] = r.has_truth;  // false: a recording without it, nothing scored (every figure null)
  if (!r.has_truth) j["lost_frames"] = j["frames_over_1m"] = j["whole_run"]["lost_frames"] = nullptr;
  // The bound's RMS over the frames from convergence on, and the efficiency: the RMS
  // error after convergence over it (1: as good as any estimator could be).
  auto bound_rms = [&](auto field) -> nlohmann::json {
    if (r.pcrlb.empty() || !r.eval.convergence_time_s) return nullptr;
    double sum = 0;
    long n = 0;
    for (const PcrlbFrame& b : r.pcrlb)
      if (b.t >= r.pcrlb.front().t + *r.eval.convergence_time_s) sum += field(b) * field(b), ++n;
    return n > 0 ? nlohmann::json(std::sqrt(sum / n)) : nlohmann::json();
  };
  const nlohmann::json pos_bound = bound_rms([](const PcrlbFrame& b) { return b.position_m; });
  const nlohmann::json ori_bound = bound_rms([](const PcrlbFrame& b) { return b.orientation_rad; });
  auto efficiency = [](const ErrorStats& e, const nlohmann::json& b) -> nlohmann::json {
    return e.count > 0 && b.is_number() && b.get<double>() > 0 ? nlohmann::json(e.rmse / b.get<double>()) : nlohmann::json();
  };
  j["pcrlb"] = r.pcrlb_unsupported.empty() ? r.pcrlb_model : r.pcrlb_unsupported;
  j["pcrlb_position_rms_m"] = pos_bound;
  j["pcrlb_orientation_rms_rad"] = ori_bound;
  j["efficiency_position"] = efficiency(r.eval.position, pos_bound);
  j["efficiency_orientation"] = efficiency(r.eval.orientation, ori_bound);
  j["position_sigma_m"] = StatsJson(r.eval.position_sigma_stats, false);
  j["position_nees"] = StatsJson(r.eval.position_nees_stats, false);
  nlohmann::json rec = nlohmann::json::array();
  for (const auto& k : r.eval.kidnap_recovery_s) rec.push_back(k ? nlohmann::json(*k) : nlohmann::json());
  j["kidnap_recovery_s"] = rec;
  j["observations_per_frame"] = r.observations_per_frame;
  if (r.feature_points) {
    j["keypoints_per_frame"] = r.keypoints_per_frame;
    j["correspondences_per_frame"] = r.correspondences_per_frame;
    j["inlier_ratio"] = r.inlier_ratio;
  }
  j["relocalizations_s"] = r.relocalizations;
  j["relocalizer_modes_rejected"] = r.rejected_modes;
  if (!r.simulated.empty()) {
    j["simulated_streams"] = r.simulated;
    j["streams_left_out"] = r.left_out.empty() ? "none" : r.left_out;
  }
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& [f, fig] : r.faults) {
    faults.push_back({{"type", sim::FaultTypeName(f.type)}, {"t", f.t},
                      {"duration_s", std::isfinite(f.duration_s) ? nlohmann::json(f.duration_s) : nlohmann::json()},
                      {"position_error_during_m", StatsJson(fig.during, true)},
                      {"position_error_after_m", StatsJson(fig.after, true)},
                      {"recovery_s", fig.recovery_s ? nlohmann::json(*fig.recovery_s) : nlohmann::json()}});
  }
  j["faults"] = faults;
  j["skipped_samples"] = r.glitches;
  // Timing fields: the only outputs that differ between identical runs.
  j["realtime_factor"] = r.pipeline_s > 0 ? r.duration_s / r.pipeline_s : 0.0;
  j["frames_per_second"] = r.pipeline_s > 0 ? r.estimates.size() / r.pipeline_s : 0.0;
  nlohmann::json stages;
  for (const std::string& s : r.times.Stages()) {
    const StageStats st = r.times.Stats(s);
    stages[s] = {{"mean", st.mean_ms}, {"p50", st.p50_ms}, {"p95", st.p95_ms}, {"max", st.max_ms}};
  }
  j["stages_ms"] = stages;
  return j;
}

void WriteRunOutputs(const std::string& dir, const RunResult& r, const RunArgs* args = nullptr) {
  StagedDirectory out(dir);  // a run's outputs appear together or not at all
  const fs::path d(out.path());
  if (args && args->dump_particles) r.video->WriteDump((d / "particles.bin").string());
  if (args && args->video) {
    const double s = r.video->Render((d / "video.mp4").string(), args->video_options);
    if (!args->quiet) {
      std::printf("semloc run: video.mp4, %ld recorded frames encoded in %.1f s (%.2f x the run's %.1f s)\n",
                  r.video->frames(), s, s / std::max(r.duration_s, 1e-9), r.duration_s);
    }
  }
  std::string est_tum, truth_tum, errors =
      "t,position_error_m,orientation_error_rad,observations,spread_m,localized,pcrlb_position_m,pcrlb_orientation_rad\n";
  // estimate.tum's companion: the estimate's covariance (its mode's particles), frame by frame.
  std::string covariance = "t,xx_m2,xy_m2,xtheta_m_rad,yy_m2,ytheta_m_rad,thetatheta_rad2,mode_mass,localized\n";
  Track truth{"ground truth", {}, {0, 90, 200}}, estimate{"estimate (MCL)", {}, {220, 40, 40}};
  for (size_t i = 0; i < r.estimates.size(); ++i) {
    const FrameEstimate& e = r.estimates[i];
    const Eigen::Matrix3d& c = e.pose.covariance;
    AppendF(&covariance, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6f,%d\n", e.t, c(0, 0), c(0, 1), c(0, 2), c(1, 1),
            c(1, 2), c(2, 2), e.pose.mode_mass, e.pose.localized ? 1 : 0);
    estimate.xy.emplace_back(e.pose.x, e.pose.y);
    if (!r.has_truth) {  // the estimate alone, at the height 0
      AppendTumLine(&est_tum, e.t, {e.pose.x, e.pose.y, 0.0}, e.pose.theta);
      continue;
    }
    AppendTumLine(&est_tum, e.t, {e.pose.x, e.pose.y, r.truth[i].position.z()}, e.pose.theta);
    AppendTumLine(&truth_tum, r.truth[i].t, r.truth[i].position, r.truth[i].yaw);
    AppendF(&errors, "%.6f,%.6f,%.6f,%d,%.6f,%d,", e.t, r.eval.position_error[i], r.eval.orientation_error[i],
            e.observations, e.pose.position_spread_m, e.pose.localized ? 1 : 0);
    if (r.pcrlb.empty()) {
      errors += ",\n";  // no bound for this run (metrics.json "pcrlb" says why)
    } else {
      AppendF(&errors, "%.6f,%.6f\n", r.pcrlb[i].position_m, r.pcrlb[i].orientation_rad);
    }
    truth.xy.push_back(r.truth[i].position.head<2>());
  }
  std::string timings = "stage,mean_ms,p50_ms,p95_ms,max_ms,count\n";
  for (const std::string& s : r.times.Stages()) {
    const StageStats st = r.times.Stats(s);
    AppendF(&timings, "%s,%.6f,%.6f,%.6f,%.6f,%zu\n", s.c_str(), st.mean_ms, st.p50_ms, st.p95_ms, st.max_ms, st.count);
  }
  WriteFileAtomically(d / "estimate.tum", est_tum);
  if (r.has_truth) {  // no truth: no errors to write
    WriteFileAtomically(d / "groundtruth.tum", truth_tum);
    WriteFileAtomically(d / "errors.csv", errors);
  }
  WriteFileAtomically(d / "estimate_covariance.csv", covariance);
  WriteFileAtomically(d / "timings.csv", timings);
  WriteFileAtomically(d / "metrics.json", MetricsJson(r).dump(1) + "\n");
  if (!r.scenario_as_run.empty()) WriteFileAtomically(d / "scenario.yaml", r.scenario_as_run);  // none for semloc eval
  if (!r.has_truth) {
    WriteFloorPlanPng((d / "trajectory.png").string(), r.map, {estimate}, r.scenario + ": estimated trajectory (no ground truth)");
    out.Commit();
    return;
  }
  WriteFloorPlanPng((d / "trajectory.png").string(), r.map, {truth, estimate},
                    r.scenario + ": true and estimated trajectories");
  std::vector<Series> error_series = {
      {"position error (m)", r.eval.t, r.eval.position_error, PaletteColour(1), {}, {}},
      {"orientation error (rad)", r.eval.t, r.eval.orientation_error, PaletteColour(0), {}, {}}};
  if (!r.pcrlb.empty()) {  // the bound under the errors
    std::vector<double> pos, ori;
    for (const PcrlbFrame& b : r.pcrlb) pos.push_back(b.position_m), ori.push_back(b.orientation_rad);
    error_series.push_back({"PCRLB position (m)", r.eval.t, pos, PaletteColour(3), {}, {}});
    error_series.push_back({"PCRLB orientation (rad)", r.eval.t, ori, PaletteColour(2), {}, {}});
  }
  WriteLinePlotPng((d / "errors.png").string(), error_series, r.scenario + ": error over time",
                   {"time (s)", "error (m, rad)"});
  out.Commit();
}

void PrintSummary(const RunResult& r) {
  const Evaluation& e = r.eval;
  std::printf("semloc run: %s, seed %llu, %zu frames, %s\n", r.scenario.c_str(),
              static_cast<unsigned long long>(r.seed), r.estimates.size(), r.description.c_str());
  if (!r.has_truth) {
    std::printf("  no ground truth: the estimates are written (estimate.tum), nothing is scored\n");
    return;
  }
  if (r.feature_points) {
    std::printf("  feature points: %.0f keypoints/frame, %.0f correspondences/frame, RANSAC inlier ratio %.3f\n",
                r.keypoints_per_frame, r.correspondences_per_frame, r.inlier_ratio);
  }
  if (e.convergence_time_s) {
    std::printf("  converged after %.1f s (localized, error < 1 m and 0.3 rad, for 10 s)\n", *e.convergence_time_s);
  } else {
    std::printf("  did NOT converge (localized, error < 1 m and 0.3 rad, for 10 s never held)\n");
  }
  std::printf("  after convergence  position m:  mean %.3f  std %.3f  rmse %.3f  p95 %.3f  max %.3f  (%zu frames)\n",
              e.position.mean, e.position.std, e.position.rmse, e.position.p95, e.position.max, e.position.count);
  std::printf("                     orient rad:  mean %.3f  std %.3f  rmse %.3f  p95 %.3f\n", e.orientation.mean,
              e.orientation.std, e.orientation.rmse, e.orientation.p95);
  std::printf("                     lost %zu frames (not localized), %zu localized frames > 1 m off\n",
              e.lost_frames, e.frames_over_1m);
  std::printf("  whole run          position m:  mean %.3f   orient rad: mean %.3f   lost %zu of %zu frames\n",
              e.position_all.mean, e.orientation_all.mean, e.lost_frames_all, e.t.size());
  const nlohmann::json m = MetricsJson(r);
  if (m.at("efficiency_position").is_number() && m.at("efficiency_orientation").is_number()) {
    std::printf("  Cramér-Rao bound   position m:  rms %.4f   orient rad: rms %.5f   the rmse is %.1f x / %.1f x it\n",
                m.at("pcrlb_position_rms_m").get<double>(), m.at("pcrlb_orientation_rms_rad").get<double>(),
                m.at("efficiency_position").get<double>(), m.at("efficiency_orientation").get<double>());
    std::printf("                     model: %s%s\n", r.pcrlb_model.c_str(),
                r.replay ? "; the simulator's noise of this scenario, assumed to be the recording's" : "");
  } else if (r.pcrlb_unsupported.empty()) {  // a bound, but no after-convergence errors to hold against it
    std::printf("  Cramér-Rao bound   no ratio: the run did not converge (model: %s)\n", r.pcrlb_model.c_str());
  } else {
    std::printf("  Cramér-Rao bound   none: %s\n", m.at("pcrlb").get<std::string>().c_str());
  }
  for (size_t k = 0; k < e.kidnap_recovery_s.size(); ++k) {
    if (e.kidnap_recovery_s[k]) std::printf("  kidnap %zu at %.1f s: recovered after %.1f s\n", k, r.kidnaps[k].t, *e.kidnap_recovery_s[k]);
    else std::printf("  kidnap %zu at %.1f s: NOT recovered\n", k, r.kidnaps[k].t);
  }
  if (!r.relocalizations.empty()) {
    std::printf("  relocalizer re-seeded the filter %zu time(s), at", r.relocalizations.size());
    for (double t : r.relocalizations) std::printf(" %.1f s", t);
    std::printf("\n");
  }
  for (const auto& [f, fig] : r.faults) {
    char length[32] = "the rest of the run";
    if (std::isfinite(f.duration_s)) std::snprintf(length, sizeof length, "%.1f s", f.duration_s);
    std::printf("  fault %s at %.1f s for %s: position error during mean %.3f max %.3f m, ", sim::FaultTypeName(f.type),
                f.t, length, fig.during.mean, fig.during.max);
    if (fig.after.count > 0) std::printf("the 10 s after mean %.3f m, ", fig.after.mean);
    if (fig.recovery_s) std::printf("back under %.1f m for %.0f s after %.1f s\n", kFaultRecoveredM, kFaultRecoveredForS, *fig.recovery_s);
    else std::printf("never back under %.1f m for %.0f s\n", kFaultRecoveredM, kFaultRecoveredForS);
  }
  if (r.rejected_modes > 0) {
    std::printf("  relocalizer guesses rejected (not finite, or not in the map's free space): %ld\n", r.rejected_modes);
  }
  if (r.glitches > 0) {
    std::printf("  skipped sensor samples: %ld\n", r.glitches);
    for (const auto& [k, v] : r.glitch_list) std::printf("    %s: %ld\n", k.c_str(), v);
  }
  if (r.method == "external") return;  // semloc eval: no pipeline ran
  std::printf("  %.2f %s per frame; pipeline %.2f s for %.1f s of data: %.0f frames/s, real-time factor %.1f"
              " (run incl. simulation %.2f s)\n",
              r.observations_per_frame, r.features == "laser" ? "scans" : r.method == "plugin" ? "observations" : "bearings", r.pipeline_s, r.duration_s, r.estimates.size() / std::max(r.pipeline_s, 1e-9),
              r.duration_s / std::max(r.pipeline_s, 1e-9), r.total_s);
  std::printf("  %-16s %10s %10s %10s\n", "stage", "mean ms", "p95 ms", "max ms");
  for (const std::string& s : r.times.Stages()) {
    const StageStats st = r.times.Stats(s);
    std::printf("  %-16s %10.4f %10.4f %10.4f\n", s.c_str(), st.mean_ms, st.p95_ms, st.max_ms);
  }
}

// Each expect: bound against the measured figure (the metric's mean over the seeds'
// runs; a run without the figure, such as one that never converged, fails it); prints
// both; true when all hold.
bool CheckExpect(const ExpectSpec& expect, const std::vector<RunResult>& runs) {
  bool ok = true;
  std::vector<nlohmann::json> metrics;
  for (const RunResult& r : runs) metrics.push_back(MetricsJson(r));
  for (const auto& [key, bound] : expect.bounds) {
    const Metric& m = *FindMetric(key);
    double sum = 0;
    for (const nlohmann::json& j : metrics) sum += MetricValue(m, j);
    const double measured = sum / metrics.size();
    const bool pass = measured <= bound;  // false for NaN
    if (std::isnan(measured)) {
      std::printf("  expect %-28s measured %8s  bound %8.4f  FAILED (a run has no value)\n", key.c_str(), "none", bound);
    } else {
      std::printf("  expect %-28s measured %8.4f  bound %8.4f  %s\n", key.c_str(), measured, bound, pass ? "ok" : "FAILED");
    }
    ok = ok && pass;
  }
  return ok;
}

// The companion of an estimate: covariance, mode mass and localized, row by row
// (estimate_covariance.csv; `localized` optional, every frame localized without it).
void ReadEstimateCompanion(const std::string& path, const std::vector<GroundTruthPose>& estimate,
                           std::vector<FrameEstimate>* frames) {
  CsvReader csv(path, {});
  const std::vector<std::string> full = {"t", "xx_m2", "xy_m2", "xtheta_m_rad", "yy_m2", "ytheta_m_rad",
                                         "thetatheta_rad2", "mode_mass", "localized"};
  const std::vector<std::string>& h = csv.header();
  const bool with_localized = h == full;
  if (!with_localized && h != std::vector<std::string>(full.begin(), full.end() - 1)) {
    csv.Fail("expected the header " + std::string("t,xx_m2,xy_m2,xtheta_m_rad,yy_m2,ytheta_m_rad,thetatheta_rad2,mode_mass[,localized]"));
  }
  size_t k = 0;
  while (csv.Next()) {
    csv.ExpectColumns(h.size());
    if (k >= estimate.size()) csv.Fail("more rows than the estimate's " + std::to_string(estimate.size()) + " poses");
    const double t = csv.Double(0);
    if (!(std::abs(t - estimate[k].t) <= 1e-6)) {
      csv.Fail("time " + std::to_string(t) + " is not the estimate's " + std::to_string(estimate[k].t));
    }
    PoseEstimate& p = (*frames)[k].pose;
    p.covariance << csv.Double(1), csv.Double(2), csv.Double(3), csv.Double(2), csv.Double(4), csv.Double(5),
        csv.Double(3), csv.Double(5), csv.Double(6);
    p.mode_mass = csv.Double(7);
    if (with_localized) {
      const long long l = csv.Int(8);
      if (l != 0 && l != 1) csv.Fail("column 'localized': expected 0 or 1");
      p.localized = l == 1;
    }
    if (!p.covariance.allFinite()) csv.Fail("a covariance entry is not a finite number");
    ++k;
  }
  if (k != estimate.size()) {
    throw InputError(path, 0, "has " + std::to_string(k) + " rows for the estimate's " + std::to_string(estimate.size()) + " poses");
  }
}

}  // namespace

RunOutcome RunScenario(const sim::Scenario& scenario, const std::string& dataset, const ExternalMethod* method) {
  const PipelineOptions options = ReadPipelineOptions(scenario);
  RunResult r = RunOnce(scenario, options, dataset, /*strict=*/false, nullptr, nullptr, /*simulate_all=*/false,
                        /*read_ahead=*/true, method);
  RunOutcome out;
  out.metrics = MetricsJson(r);
  out.estimates = std::move(r.estimates);
  out.truth = std::move(r.truth);
  out.eval = std::move(r.eval);
  out.times = std::move(r.times);
  return out;
}

int RunEvalCommand(const EvalArgs& a) {
  if (!(a.max_dt_s >= 0) || !std::isfinite(a.max_dt_s)) {
    throw InputError("<command line>", 0, "--max-dt: expected a finite time >= 0 (s)");
  }
  const fs::path data(a.dataset);
  if (!IsRegularFile(data / "meta.json")) throw InputError(a.dataset, 0, "not a dataset directory (no meta.json)");
  const DatasetMeta meta = DatasetMetaFromJson(ReadFile((data / "meta.json").string()), (data / "meta.json").string());
  const std::vector<GroundTruthPose> truth = ReadGroundTruth(a.dataset);
  if (truth.empty()) {
    throw InputError((data / "groundtruth.tum").string(), 0, "has no poses: this recording has no ground truth to score against");
  }
  const std::vector<GroundTruthPose> estimate = ReadTum(a.estimate);
  std::vector<FrameEstimate> frames(estimate.size());
  for (size_t k = 0; k < estimate.size(); ++k) {
    frames[k].t = estimate[k].t;
    frames[k].pose.x = estimate[k].position.x(), frames[k].pose.y = estimate[k].position.y();
    frames[k].pose.theta = estimate[k].yaw;
    frames[k].pose.localized = true;  // unless the companion says otherwise
  }
  std::string companion = a.covariance;
  if (companion.empty()) {
    const fs::path beside = fs::path(a.estimate).parent_path() / "estimate_covariance.csv";
    if (IsRegularFile(beside)) companion = beside.string();
  }
  if (!companion.empty()) ReadEstimateCompanion(companion, estimate, &frames);
  // Each estimate with the truth nearest in time, one to one (both are in time order).
  RunResult r;
  size_t j = 0;
  long unpaired = 0;
  for (FrameEstimate& f : frames) {
    while (j + 1 < truth.size() && std::abs(truth[j + 1].t - f.t) <= std::abs(truth[j].t - f.t)) ++j;
    if (j < truth.size() && std::abs(truth[j].t - f.t) <= a.max_dt_s) {
      r.truth.push_back(truth[j]);
      r.estimates.push_back(std::move(f));
      ++j;
    } else {
      ++unpaired;
    }
  }
  if (r.estimates.empty()) {
    throw InputError(a.estimate, 0, "no pose within --max-dt " + std::to_string(a.max_dt_s) + " s of a ground-truth pose");
  }
  if (unpaired > 0) {
    std::fprintf(stderr, "warning: %s: %ld of %zu poses have no ground-truth pose within %g s and are left out\n",
                 a.estimate.c_str(), unpaired, estimate.size(), a.max_dt_s);
  }
  r.kidnaps = ReadEvents(a.dataset);  // none without events.csv
  r.eval = EvaluateEstimates(r.truth, r.estimates, r.kidnaps, /*with_covariance=*/!companion.empty());
  r.scenario = meta.scenario;
  r.seed = meta.seed;
  r.method = "external";
  r.features = "unknown";
  r.description = "the trajectory " + a.estimate + (companion.empty() ? "" : " with " + companion);
  r.pcrlb_unsupported = "not computed for a trajectory semloc did not make (semloc eval)";
  r.glitches = unpaired;
  if (unpaired > 0) r.glitch_list.emplace_back("poses without a ground-truth pose within --max-dt", unpaired);
  if (IsRegularFile(data / "map.json")) {
    r.map = FloorPlanFromJson(ReadFile((data / "map.json").string()), (data / "map.json").string());
  }
  r.duration_s = r.truth.back().t - r.truth.front().t;
  if (!a.quiet) PrintSummary(r);
  if (!a.output.empty()) WriteRunOutputs(a.output, r);
  return 0;
}

void RunScenarioInto(const std::string& scenario_file, const std::vector<std::string>& overrides,
                     const std::string& dir) {
  const sim::Scenario scenario = sim::LoadScenario(scenario_file, overrides);
  WriteRunOutputs(dir, RunOnce(scenario, ReadPipelineOptions(scenario), ""));
}

int RunVideoCommand(const VideoArgs& args) {
  const std::string dump = (fs::path(args.run_dir) / "particles.bin").string();
  const VideoRecorder rec = ReadVideoDump(dump);
  if (args.options.still_s >= 0 && args.output.empty()) throw InputError("<command line>", 0, "--still: name the PNG with -o");
  const std::string out = args.output.empty() ? (fs::path(args.run_dir) / "video.mp4").string() : args.output;
  const double s = rec.Render(out, args.options);
  if (!args.quiet) std::printf("semloc video: %ld recorded frames -> %s in %.1f s\n", rec.frames(), out.c_str(), s);
  return 0;
}

int RunPipelineCommand(const RunArgs& args) {
  const sim::Scenario scenario = sim::LoadScenario(args.scenario, args.overrides);
  const PipelineOptions options = ReadPipelineOptions(scenario);
  const ExpectSpec expect = ReadExpect(scenario);  // a bad bound is an error before the run, with or without --check
  const bool record = args.video || args.dump_particles;
  if (!args.quiet && args.dataset.empty()) {
    const SensorStreams made =
        args.simulate_all ? sim::EnabledStreams(scenario) : StreamsToSimulate(scenario, TraitsOf(options, scenario.sensors.odometry.enabled), record);
    const SensorStreams left_out = sim::EnabledStreams(scenario).Without(made);
    std::fprintf(stderr, "semloc run: simulating %s", made.Describe().c_str());
    if (left_out.Any()) {
      std::fprintf(stderr, "; not %s (nothing reads it; --simulate-all does)", left_out.Describe().c_str());
    }
    std::fprintf(stderr, "\n");
  }
  WarnIfOverBudget("semloc run " + args.scenario,
                   args.dataset.empty()
                       ? EstimateRunMemory(scenario, std::max(options.filter.particles, options.filter.initial_particles))
                       : EstimateReplayMemory(args.dataset));
  std::optional<Progress> progress;
  progress.emplace("semloc run", 0, "frames", args.quiet);
  RunResult r = RunOnce(scenario, options, args.dataset, args.strict, &*progress, record ? &args.video_options : nullptr,
                        args.simulate_all, args.read_ahead);  // throws before anything is written
  progress.reset();
  WriteRunOutputs(args.output_dir, r, &args);
  if (!args.quiet) PrintSummary(r);
  if (!args.check) return 0;
  const int seeds = expect.seeds;
  r.video.reset();
  std::vector<RunResult> runs;
  runs.push_back(std::move(r));
  Progress seed_progress("semloc run --check", args.dataset.empty() ? seeds - 1 : 0, "more seeds", args.quiet);
  for (int k = 1; k < seeds && args.dataset.empty(); ++k) {
    seed_progress.Advance();
    std::vector<std::string> o = args.overrides;
    o.push_back("seed=" + std::to_string(scenario.seed + k));
    const sim::Scenario sk = sim::LoadScenario(args.scenario, o);
    runs.push_back(RunOnce(sk, ReadPipelineOptions(sk), ""));
  }
  std::printf("semloc run --check: %s over %zu seed(s)\n", scenario.name.c_str(), runs.size());
  return CheckExpect(expect, runs) ? 0 : 3;
}

namespace {

int AblateFeaturePoints(const AblateArgs& args) {
  const sim::Scenario base = sim::LoadScenario(args.scenario, args.overrides);
  struct Row {
    std::vector<double> pm, ps, om, os, conv;
  } rows[2];
  Progress progress("semloc ablate feature-points", 2L * args.seeds, "runs");
  for (int k = 0; k < args.seeds; ++k) {
    for (int with = 0; with < 2; ++with) {
      std::vector<std::string> o = args.overrides;
      o.push_back("seed=" + std::to_string(base.seed + k));
      o.push_back(std::string("localization.feature_points=") + (with ? "true" : "false"));
      const sim::Scenario s = sim::LoadScenario(args.scenario, o);
      const RunResult r = RunOnce(s, ReadPipelineOptions(s), "");
      progress.Advance();
      rows[with].pm.push_back(r.eval.position.mean);
      rows[with].ps.push_back(r.eval.position.std);
      rows[with].om.push_back(r.eval.orientation.mean);
      rows[with].os.push_back(r.eval.orientation.std);
      rows[with].conv.push_back(r.eval.convergence_time_s.value_or(NAN));
      std::fprintf(stderr, "  seed %llu %s: position %.3f m, orientation %.3f rad\n",
                   static_cast<unsigned long long>(base.seed + k), with ? "with" : "without", r.eval.position.mean,
                   r.eval.orientation.mean);
    }
  }
  auto mean = [](const std::vector<double>& v) { return Stats(v).mean; };
  auto ci = [](const std::vector<double>& v, const char* format) { return FormatInterval(MeanInterval(v), format); };
  std::string t;
  AppendF(&t, "Table I analog: %s, %d seeds (mean over seeds [95 %% Student t interval]); paper values in parentheses "
              "after them\n\n",
          base.name.c_str(), args.seeds);
  AppendF(&t, "| Error | Without feature points | With feature points |\n|---|---|---|\n");
  AppendF(&t, "| Mean (m) | %s (0.47) | %s (0.40) |\n", ci(rows[0].pm, "%.3f").c_str(), ci(rows[1].pm, "%.3f").c_str());
  AppendF(&t, "| Std (m) | %.3f (0.19) | %.3f (0.16) |\n", mean(rows[0].ps), mean(rows[1].ps));
  AppendF(&t, "| Mean (rad) | %s (0.20) | %s (0.09) |\n", ci(rows[0].om, "%.3f").c_str(), ci(rows[1].om, "%.3f").c_str());
  AppendF(&t, "| Std (rad) | %.3f (0.19) | %.3f (0.06) |\n", mean(rows[0].os), mean(rows[1].os));
  AppendF(&t, "| Convergence (s) | %s | %s |\n", ci(rows[0].conv, "%.1f").c_str(), ci(rows[1].conv, "%.1f").c_str());
  // The same seeds ran both ways: paired differences.
  t += "\nWith minus without, paired by seed: mean difference [95 % paired t interval]; two-sided p of the paired t "
       "test / of the Wilcoxon signed-rank test (exact); with / without, the ratio of the means [95 % Fieller "
       "interval]\n\n| Error | Difference | p (t) | p (Wilcoxon) | Ratio |\n|---|---|---|---|---|\n";
  const std::pair<const char*, const std::vector<double>*> paired[][2] = {
      {{"Mean (m)", &rows[1].pm}, {"", &rows[0].pm}},
      {{"Mean (rad)", &rows[1].om}, {"", &rows[0].om}},
      {{"Convergence (s)", &rows[1].conv}, {"", &rows[0].conv}}};
  for (const auto& p : paired) {
    const PairedComparison c = ComparePaired(*p[0].second, *p[1].second);
    AppendF(&t, "| %s | %s | %.2g | %.2g | %s |\n", p[0].first, FormatInterval(c.difference, "%+.4f").c_str(), c.t_p,
            c.wilcoxon_p, FormatInterval(PairedRatioInterval(*p[0].second, *p[1].second), "%.3f").c_str());
  }
  std::fputs(t.c_str(), stdout);
  if (!args.output.empty()) WriteFileAtomically(args.output, t);
  return 0;
}

// AKAZE vs ORB vs synthetic feature points on one scenario (issue: the seed says AKAZE
// tracked better and ORB was faster; this measures it). Detect and describe are timed
// as separate calls (image_features.fused=false) so each has its own row.
int AblateFeatures(const AblateArgs& args) {
  const sim::Scenario base = sim::LoadScenario(args.scenario, args.overrides);
  if (!base.sensors.images.enabled || !base.sensors.features.enabled) {
    throw InputError(base.file, 0,
                     "ablate features: the scenario needs sensors.images (AKAZE, ORB) and sensors.features "
                     "(synthetic), e.g. scenarios/classroom_images.yaml");
  }
  const char* methods[] = {"akaze", "orb", "synthetic"};
  const char* stages[] = {"features_detect", "features_describe", "features_match", "features_ransac"};
  struct Row {
    std::vector<double> pm, om, conv, keypoints, corr, inlier_ratio, ms[4], frame_ms;
  } rows[3];
  Progress progress("semloc ablate features", 3L * args.seeds, "runs");
  for (int k = 0; k < args.seeds; ++k) {
    for (int m = 0; m < 3; ++m) {
      std::vector<std::string> o = args.overrides;
      o.push_back("seed=" + std::to_string(base.seed + k));
      o.push_back(std::string("localization.features=") + methods[m]);
      o.push_back("localization.feature_points=true");
      o.push_back("localization.image_features.fused=false");
      const sim::Scenario s = sim::LoadScenario(args.scenario, o);
      const RunResult r = RunOnce(s, ReadPipelineOptions(s), "");
      progress.Advance();
      Row& row = rows[m];
      row.pm.push_back(r.eval.position.mean);
      row.om.push_back(r.eval.orientation.mean);
      row.conv.push_back(r.eval.convergence_time_s.value_or(NAN));
      row.keypoints.push_back(r.keypoints_per_frame);
      row.corr.push_back(r.correspondences_per_frame);
      row.inlier_ratio.push_back(r.inlier_ratio);
      for (int st = 0; st < 4; ++st) {
        const auto names = r.times.Stages();
        const bool has = std::find(names.begin(), names.end(), stages[st]) != names.end();
        row.ms[st].push_back(has ? r.times.Stats(stages[st]).mean_ms : 0.0);
      }
      row.frame_ms.push_back(1000 * r.pipeline_s / std::max<size_t>(1, r.estimates.size()));
      std::fprintf(stderr, "  seed %llu %-9s: position %.3f m, orientation %.4f rad, inlier ratio %.3f, %.1f ms/frame\n",
                   static_cast<unsigned long long>(base.seed + k), methods[m], r.eval.position.mean,
                   r.eval.orientation.mean, r.inlier_ratio, row.frame_ms.back());
    }
  }
  auto mean = [](const std::vector<double>& v) { return Stats(v).mean; };
  auto ci = [](const std::vector<double>& v, const char* format) { return FormatInterval(MeanInterval(v), format); };
  std::string t;
  AppendF(&t, "Feature front ends: %s, %d seed(s), images %dx%d (mean over seeds [95 %% Student t interval]; times "
              "are means per camera frame, one run at a time)\n\n",
          base.name.c_str(), args.seeds, base.sensors.images.width, base.sensors.images.height);
  AppendF(&t, "| Features | Position (m) | Orientation (rad) | Convergence (s) | Keypoints | Matches | Inlier ratio |"
              " Detect (ms) | Describe (ms) | Match (ms) | RANSAC (ms) | Pipeline (ms/frame) |\n");
  AppendF(&t, "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int m = 0; m < 3; ++m) {
    const Row& row = rows[m];
    AppendF(&t, "| %s | %s | %s | %.1f | %.0f | %.0f | %.3f | %.2f | %.2f | %.2f | %.2f | %.1f |\n", methods[m],
            ci(row.pm, "%.3f").c_str(), ci(row.om, "%.4f").c_str(), mean(row.conv), mean(row.keypoints),
            mean(row.corr), mean(row.inlier_ratio), mean(row.ms[0]), mean(row.ms[1]), mean(row.ms[2]),
            mean(row.ms[3]), mean(row.frame_ms));
  }
  t += "\nAgainst synthetic feature points, paired by seed: mean difference of the position error (m) [95 % paired t "
       "interval]; two-sided p of the paired t test / of the Wilcoxon signed-rank test (exact)\n\n"
       "| Features | Position difference (m) | p (t) | p (Wilcoxon) |\n|---|---|---|---|\n";
  for (int m = 0; m < 2; ++m) {
    const PairedComparison c = ComparePaired(rows[m].pm, rows[2].pm);
    AppendF(&t, "| %s | %s | %.2g | %.2g |\n", methods[m], FormatInterval(c.difference, "%+.4f").c_str(), c.t_p,
            c.wilcoxon_p);
  }
  std::fputs(t.c_str(), stdout);
  if (!args.output.empty()) WriteFileAtomically(args.output, t);
  return 0;
}

}  // namespace

int RunAblateCommand(const AblateArgs& args) {
  if (args.seeds < 1) throw InputError("<command line>", 0, "--seeds: expected >= 1");
  if (args.what == "feature-points") return AblateFeaturePoints(args);
  if (args.what == "features") return AblateFeatures(args);
  throw InputError("<command line>", 0,
                   "ablate: unknown ablation '" + args.what + "' (expected feature-points or features)");
}

}  // namespace semloc::harness
