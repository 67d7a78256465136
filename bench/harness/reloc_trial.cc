#include "bench/harness/reloc_trial.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>

#include "bench/harness/options.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/rng.h"
#include "localization/laser/laser_mcl.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"
#include "sim/simulator.h"

namespace semloc::harness {
namespace {

// ln 99: against one look-alike of equal prior, a Bayesian decision on the scans puts
// less than 99 % on the truth when the truth's advantage is below this.
const double kUndecidable = std::log(99.0);

bool Within(const PoseEstimate& e, const Eigen::Vector3d& truth) {
  return std::hypot(e.x - truth.x(), e.y - truth.y()) <= 0.5 && std::abs(AngleDiff(e.theta, truth.z())) <= 10 * kPi / 180;
}

// A filter's own log-likelihood of frame k's measurements at a pose (x, y, theta).
using FrameLogLikelihood = std::function<double(size_t k, double x, double y, double theta)>;

// The frames' log-likelihoods summed from frame `start`, along the true trajectory moved
// rigidly so that its last pose becomes `end`.
double TrajectoryLogLikelihood(const FrameLogLikelihood& frame_ll, const std::vector<Eigen::Vector3d>& truth,
                               size_t start, const Eigen::Vector3d& end) {
  const Eigen::Vector3d& t_end = truth.back();
  const double turn = AngleDiff(end.z(), t_end.z());
  const Eigen::Rotation2Dd rotate(turn);
  double sum = 0;
  for (size_t k = start; k < truth.size(); ++k) {
    const Eigen::Vector2d p = end.head<2>() + rotate * (truth[k].head<2>() - t_end.head<2>());
    const double ll = frame_ll(k, p.x(), p.y(), WrapAngle(truth[k].z() + turn));
    if (std::isfinite(ll)) sum += ll;
  }
  return sum;
}

// The best TrajectoryLogLikelihood near `end` (pattern search from 5 cm and 0.02 rad
// steps down to 5 mm): the fit of a place, not of one pose on the map's raster.
double BestFitNear(const FrameLogLikelihood& frame_ll, const std::vector<Eigen::Vector3d>& truth, size_t start,
                   Eigen::Vector3d end) {
  double best = TrajectoryLogLikelihood(frame_ll, truth, start, end);
  Eigen::Vector3d step(0.05, 0.05, 0.02);
  while (step.x() >= 0.005) {
    bool moved = false;
    for (int d = 0; d < 3; ++d) {
      for (double sign : {-1.0, 1.0}) {
        Eigen::Vector3d trial = end;
        trial[d] += sign * step[d];
        const double ll = TrajectoryLogLikelihood(frame_ll, truth, start, trial);
        if (ll > best) best = ll, end = trial, moved = true;
      }
    }
    if (!moved) step /= 2;
  }
  return best;
}

// How much better the truth's place explains a trial's measurements than the place a
// filter ended at, each at its best fit nearby (BestFitNear), in the filter's own
// likelihood: near 0, that likelihood cannot tell the two places apart. Scoring only:
// it reads the truth.
double TruthAdvantage(const FrameLogLikelihood& frame_ll, const std::vector<Eigen::Vector3d>& truth, size_t start,
                      const PoseEstimate& end) {
  return BestFitNear(frame_ll, truth, start, truth.back()) -
         BestFitNear(frame_ll, truth, start, Eigen::Vector3d(end.x, end.y, end.theta));
}

// Success: within the bound at every frame of the last second (rate_hz frames).
void Score(const std::vector<char>& ok, size_t start, double rate_hz, TrialOutcome* out) {
  const size_t n = ok.size();
  const size_t hold = static_cast<size_t>(std::ceil(rate_hz));
  size_t first_good = n;
  for (size_t k = n; k-- > start && ok[k];) first_good = k;
  out->success = n - first_good >= hold;
  if (first_good < n) out->converged_s = first_good / rate_hz;
  if (!out->success) out->ended_within = n > 0 && ok.back();
}

// The protocol's part of method m's options: the particles, the filter's own stream,
// augmented MCL for kAugmented only, global initialisation.
PipelineOptions BaseOptions(Method m, const Scene& sc, const MethodSettings& ms, const std::string& stream) {
  PipelineOptions o = sc.pipeline;
  o.filter.particles = ms.particles;
  o.filter.initial_particles = ms.initial_particles;
  o.filter.seed = DeriveSeed(ms.seed, stream + ".mcl" + std::to_string(m));
  // The protocol's methods differ in augmented MCL only: the scenario's rates
  // (localization.filter.augmented, default 0.001 / 0.1) for that method, none for the others.
  if (m != kAugmented) o.filter.alpha_slow = o.filter.alpha_fast = 0;
  o.global_init = true;
  return o;
}

}  // namespace

const char* MethodName(int m, bool camera) {
  static constexpr const char* kNames[kMethods] = {"Particle filter, global init", "Augmented MCL (alpha_slow/alpha_fast)",
                                                   "Relo-Net + particle filter",
                                                   "True pose as the seed + particle filter (upper bound)"};
  if (m < 0 || m >= kMethods) throw std::logic_error("MethodName: no method " + std::to_string(m));
  return camera && m == kReloNet ? "Bearing resection + particle filter" : kNames[m];
}

sim::ScanSequence SiteTrial(const Scene& sc, const Eigen::Vector2d& site, int trial, uint64_t seed,
                            const std::string& stream, double trial_s) {
  Rng rng(seed, stream);
  const double theta0 = rng.Uniform(-kPi, kPi);
  const double omega = (trial % 2 ? -0.5 : 0.5);
  sim::LaserModel laser(sc.scenario.sensors.laser, rng.Bits());
  sim::OdometryModel odometry(sc.scenario.sensors.odometry, rng.Bits());
  const double rate = sc.scenario.sensors.laser.rate_hz;
  const int n = static_cast<int>(std::lround(trial_s * rate));
  return sim::RotateInPlace(*sc.world, &laser, &odometry, site, theta0, omega, n, rate);
}

TrialOutcome RunTrial(LaserLocalizer* localizer, const TrialInput& in, size_t start) {
  TrialOutcome out;
  const size_t n = in.scans.size();
  std::vector<char> ok(n, 0);
  for (size_t k = start; k < n; ++k) {
    SensorFrame frame;
    frame.index = static_cast<int64_t>(k);
    frame.t = k / in.rate_hz;
    frame.odom = {in.odom[k]};
    frame.scan = in.scans[k];
    out.last = localizer->Process(frame).pose;
    ok[k] = Within(out.last, in.truth[k]);
  }
  Score(ok, start, in.rate_hz, &out);
  if (!out.success && !out.ended_within) {
    // Each scan's beams are selected once, not once per pose scored.
    const LaserMcl& mcl = localizer->filter();
    std::vector<LaserMcl::ScanBeams> beams(n);
    for (size_t k = start; k < n; ++k) beams[k] = mcl.Beams(in.scans[k]);
    const FrameLogLikelihood scan_ll = [&](size_t k, double x, double y, double theta) {
      return mcl.LogLikelihood(beams[k], x, y, theta);
    };
    out.truth_advantage = TruthAdvantage(scan_ll, in.truth, start, out.last);
  }
  return out;
}

CameraTrial SimulateCameraTrial(const Scene& sc, const Eigen::Vector2d& site, int trial, uint64_t seed,
                                const std::string& stream, double trial_s) {
  Rng rng(seed, stream);
  sim::Scenario s = sc.scenario;
  s.seed = rng.Bits();  // the trial's sensor noise
  s.duration_s = trial_s;
  sim::TrajectorySpec& tr = s.trajectory;
  sim::Waypoint w;
  w.position = site;
  w.has_heading = true;
  w.heading_rad = rng.Uniform(-kPi, kPi);
  tr.waypoints = {w};
  const double mean_rate = 0.5;
  tr.rotations = {{0, (trial % 2 ? -1 : 1) * mean_rate * trial_s}};
  tr.max_yaw_rate_rad_s = 1.875 * mean_rate;  // the quintic turn's peak: it then lasts trial_s
  tr.pauses.clear();
  tr.kidnaps.clear();
  tr.loop = false;
  tr.gait = sim::GaitSpec{};
  s.faults.clear();
  const bool odometry = s.sensors.odometry.enabled;
  sim::Simulator simulator(s, sim::EnabledStreams(s).And(TraitsOf(sc.pipeline, odometry).consumed));
  CameraTrial out;
  out.rate_hz = simulator.frame_rate_hz();
  for (SensorFrame frame; simulator.Next(&frame);) {
    const GroundTruthPose& g = simulator.truth();
    out.frames.push_back(frame);
    out.truth.emplace_back(g.position.x(), g.position.y(), g.yaw);
  }
  return out;
}

TrialOutcome RunCameraMethod(Method m, const Scene& sc, const CameraTrial& in, const MethodSettings& ms,
                             const std::string& stream) {
  if (m == kOracle) throw std::logic_error("RunCameraMethod: camera scenes have no true-pose seed");
  PipelineOptions o = BaseOptions(m, sc, ms, stream);
  o.resection.enabled = m == kReloNet;
  SemanticLocalizer localizer(sc.scenario.world, o, /*fuse_laser=*/false);
  TrialOutcome out;
  std::vector<char> ok(in.frames.size(), 0);
  std::vector<std::vector<BearingObservation>> bearings(in.frames.size());
  for (size_t k = 0; k < in.frames.size(); ++k) {
    FrameEstimate e = localizer.Process(in.frames[k]);
    out.last = e.pose;
    ok[k] = Within(e.pose, in.truth[k]);
    bearings[k] = std::move(e.bearings);
  }
  Score(ok, 0, in.rate_hz, &out);
  if (!out.success && !out.ended_within) {
    const SemanticMcl& mcl = localizer.filter();
    const FrameLogLikelihood bearing_ll = [&](size_t k, double x, double y, double theta) {
      return bearings[k].empty() ? 0.0 : mcl.LogLikelihood(bearings[k], x, y, theta);
    };
    out.truth_advantage = TruthAdvantage(bearing_ll, in.truth, 0, out.last);
  }
  return out;
}

// One trial of one method; the pipeline sees the scans, odometry and nothing else
// (truth only scores it).
PipelineOptions MethodOptions(Method m, const Scene& sc, int scene_index, const TrialInput& in,
                              const RelocationNet* net, const MethodSettings& ms, const std::string& stream) {
  PipelineOptions o = BaseOptions(m, sc, ms, stream);
  o.relocalizer_predictor = nullptr;
  if (m != kOracle && m != kReloNet) return o;
  if (!net) throw std::logic_error("MethodOptions: Relo-Net and the true-pose seed need the model");
  const size_t need = static_cast<size_t>(ScansForChannels(net->image_options().channels));
  if (m == kOracle) {
    // What the particle filter makes of a perfect prediction: seeded the same way around
    // the true pose, at the scan a first query would have.
    const Eigen::Vector3d& at = in.truth[need - 1];
    o.global_init = false;
    o.prior_x = at.x(), o.prior_y = at.y(), o.prior_theta = at.z();
    o.prior_sigma_xy = ms.radius_m, o.prior_sigma_theta = ms.half_angle_rad;
  }
  if (m != kReloNet) return o;
  // Relo-Net: the pipeline's relocalizer asks the CNN at `queries` scans 1 s apart;
  // one round per trial (the kidnap is the trial's start).
  RelocalizerOptions& r = o.relocalizer;
  r.scans = static_cast<int>(need);
  r.queries = ms.queries;
  r.query_every_scans = std::max(1, static_cast<int>(std::lround(in.rate_hz)));
  r.scene = scene_index;
  r.min_mode_weight = ms.min_mode_weight;
  r.radius_m = ms.radius_m, r.half_angle_rad = ms.half_angle_rad;
  r.trigger = 1;  // w_fast < 0 never holds: no second round within a trial
  const size_t last = need - 1 + static_cast<size_t>(ms.queries - 1) * r.query_every_scans;
  if (last >= in.scans.size()) throw InputError("<command line>", 0, "--queries: more than the trial's scans hold");
  o.relocalizer_predictor = RelocationNetPredictor(*net);
  return o;
}

void MergeCnnStats(const CnnStats& one, CnnStats* total) {
  total->position_m.insert(total->position_m.end(), one.position_m.begin(), one.position_m.end());
  total->heading_rad.insert(total->heading_rad.end(), one.heading_rad.begin(), one.heading_rad.end());
  total->inference_ms.insert(total->inference_ms.end(), one.inference_ms.begin(), one.inference_ms.end());
  total->scene_right += one.scene_right;
  total->scene_total += one.scene_total;
  total->seeded += one.seeded;
  total->strongest_covers += one.strongest_covers;
  total->some_covers += one.some_covers;
  total->some_covers_position += one.some_covers_position;
  total->modes_seeded += one.modes_seeded;
}

TrialOutcome RunMethod(Method m, const Scene& sc, int scene_index, const TrialInput& in, const RelocationNet* net,
                       const MethodSettings& ms, const std::string& stream, CnnStats* cnn) {
  PipelineOptions o = MethodOptions(m, sc, scene_index, in, net, ms, stream);
  if (m == kOracle) {
    LaserLocalizer localizer(sc.grid, o);
    return RunTrial(&localizer, in, static_cast<size_t>(ScansForChannels(net->image_options().channels)) - 1);
  }
  if (m != kReloNet) {
    LaserLocalizer localizer(sc.grid, o);
    return RunTrial(&localizer, in, 0);
  }
  std::vector<double> inference_ms;
  o.relocalizer_predictor = [&inference_ms, cnn_predictor = o.relocalizer_predictor](
                                const std::vector<const LaserScan*>& scans) {
    const auto t0 = std::chrono::steady_clock::now();
    RelocPrediction p = cnn_predictor(scans);
    inference_ms.push_back(1000 * Seconds(t0));
    return p;
  };
  LaserLocalizer localizer(sc.grid, o);
  TrialOutcome out = RunTrial(&localizer, in, 0);
  const std::optional<Relocalizer::Round>& round = localizer.last_relocalization();
  if (!round) throw std::logic_error("RunMethod: the trial ended before its relocalization round");
  // The CNN alone at the first query.
  const RelocPrediction& first = round->predictions.front();
  cnn->inference_ms.push_back(inference_ms.front());
  ++cnn->scene_total;
  if (first.scene == scene_index) {
    ++cnn->scene_right;
    const Eigen::Vector3d& at = in.truth[round->query_scans.front()];
    cnn->position_m.push_back(std::hypot(first.x - at.x(), first.y - at.y()));
    cnn->heading_rad.push_back(std::abs(AngleDiff(first.theta, at.z())));
  }
  if (!round->in_map) {  // the wrong map: a failed trial, and the method's own
    TrialOutcome wrong;
    wrong.wrong_scene = true;
    return wrong;
  }
  ++cnn->seeded;
  const std::vector<PoseHypothesis>& modes = round->modes;
  const Eigen::Vector3d& at = in.truth[round->query_scans.back()];
  auto covers = [&](const PoseHypothesis& h) {
    return std::hypot(h.x - at.x(), h.y - at.y()) <= ms.radius_m &&
           std::abs(AngleDiff(h.theta, at.z())) <= ms.half_angle_rad;
  };
  // Every mode may have been rejected (not finite, or outside the map's free space):
  // then no mode covers the truth. modes[0] of that empty list was a crash.
  cnn->strongest_covers += !modes.empty() && covers(modes.front());
  cnn->some_covers += std::any_of(modes.begin(), modes.end(), covers);
  cnn->some_covers_position += std::any_of(modes.begin(), modes.end(), [&](const PoseHypothesis& h) {
    return std::hypot(h.x - at.x(), h.y - at.y()) <= ms.radius_m;
  });
  cnn->modes_seeded += static_cast<int>(modes.size());
  return out;
}

void CountFailure(const TrialOutcome& r, std::array<int, 3>* failed) {
  if (!r.success) ++(*failed)[r.ended_within ? 0 : r.wrong_scene || r.truth_advantage >= kUndecidable ? 2 : 1];
}


}  // namespace semloc::harness
