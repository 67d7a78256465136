#include "bench/harness/reloc.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>

#include <Eigen/Geometry>

#include "bench/harness/options.h"
#include "bench/harness/plot.h"
#include "core/angles.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/rng.h"
#include "localization/laser/laser_mcl.h"
#include "localization/laser/mode_verifier.h"
#include "localization/pipeline.h"
#include "localization/reloc/relocation_net.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::harness {
namespace {

constexpr double kSampleClearanceM = 0.35;  // training poses keep this far from obstacles
constexpr double kSiteClearanceM = 0.6;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// One scene: its scenario, occupancy grid (rasterised at the laser's height), Bullet
// world for simulating scans, and the free cells poses are drawn from.
struct Scene {
  sim::Scenario scenario;
  OccupancyGrid grid;
  std::unique_ptr<sim::CollisionWorld> world;
  std::unique_ptr<LikelihoodField> field;
  SceneBounds bounds;
  std::vector<int> cells;  // free cells with kSampleClearanceM clearance
  // The scenario's localization settings, as semloc run reads them (the filter, the
  // laser model, localization.laser.verify): every trial runs this pipeline.
  PipelineOptions pipeline;
};

std::vector<std::unique_ptr<Scene>> LoadScenes(const std::vector<std::string>& files,
                                               const std::vector<std::string>& overrides) {
  if (files.empty()) throw InputError("<command line>", 0, "expected at least one scenario");
  std::vector<std::unique_ptr<Scene>> scenes;
  for (const std::string& f : files) {
    auto s = std::make_unique<Scene>();
    s->scenario = sim::LoadScenario(f, overrides);
    if (!s->scenario.sensors.laser.enabled) {
      throw InputError(f, 0, "relocation needs a laser (sensors.laser)");
    }
    const PipelineOptions pipeline = ReadPipelineOptions(s->scenario);
    s->pipeline = pipeline;
    if (s->pipeline.method != LocalizationMethod::kLaser) throw InputError(f, 0, "relocation needs localization.method: laser");
    s->grid = RasterizeFloorPlan(s->scenario.world, pipeline.laser_grid_resolution_m, pipeline.laser_height_m);
    s->world = std::make_unique<sim::CollisionWorld>(s->scenario.world);
    LikelihoodFieldOptions lf;
    lf.range_max_m = s->scenario.sensors.laser.range_max_m;
    s->field = std::make_unique<LikelihoodField>(s->grid, lf);
    const OccupancyGrid& g = s->grid;
    for (int cy = 0; cy < g.height; ++cy)
      for (int cx = 0; cx < g.width; ++cx)
        if (g.at(cx, cy) == OccupancyGrid::kFree && s->field->DistanceM(cx, cy) >= kSampleClearanceM)
          s->cells.push_back(cy * g.width + cx);
    if (s->cells.empty()) throw InputError(f, 0, "no free space with clearance for relocation poses");
    s->bounds.name = s->scenario.name;
    s->bounds.x_min = g.origin_x;
    s->bounds.x_max = g.origin_x + g.width * g.resolution_m;
    s->bounds.y_min = g.origin_y;
    s->bounds.y_max = g.origin_y + g.height * g.resolution_m;
    scenes.push_back(std::move(s));
  }
  return scenes;
}

bool FreeWithClearance(const Scene& s, double x, double y, double clearance) {
  int cx, cy;
  return s.grid.CellOf(x, y, &cx, &cy) && s.grid.at(cx, cy) == OccupancyGrid::kFree &&
         s.field->DistanceM(cx, cy) >= clearance;
}

// Samples: a pose drawn over the free space, and the ScansForChannels scans ending there
// from a short motion before it -- rotating in place (half of them) or driving forward.
std::vector<RelocSample> MakeSamples(const Scene& s, int scene_index, int count, const LaserImageOptions& image,
                                     uint64_t seed, const std::string& stream) {
  Rng rng(seed, "reloc." + stream + "." + s.scenario.name);
  sim::LaserModel laser(s.scenario.sensors.laser, rng.Bits());
  const int scans = ScansForChannels(image.channels);
  const double dt = 1.0 / s.scenario.sensors.laser.rate_hz;
  std::vector<RelocSample> out;
  out.reserve(count);
  while (static_cast<int>(out.size()) < count) {
    const int cell = s.cells[rng.UniformInt(static_cast<int>(s.cells.size()))];
    const Eigen::Vector2d c = s.grid.CellCentre(cell % s.grid.width, cell / s.grid.width);
    const double x = c.x() + rng.Uniform(-0.5, 0.5) * s.grid.resolution_m;
    const double y = c.y() + rng.Uniform(-0.5, 0.5) * s.grid.resolution_m;
    const double theta = rng.Uniform(-kPi, kPi);
    const bool rotate = rng.Uniform() < 0.5;
    const double dtheta = (rng.Uniform() < 0.5 ? -1 : 1) * rng.Uniform(0.3, 1.0) * dt;  // 0.3-1 rad/s
    const double step = rotate ? 0.0 : rng.Uniform(0.2, 0.6) * dt;                     // 0.2-0.6 m/s
    std::vector<LaserScan> taken(scans);
    std::vector<const LaserScan*> ptr(scans);
    bool ok = true;
    for (int k = 0; k < scans && ok; ++k) {
      const int back = scans - 1 - k;  // scans before the newest
      const double th = theta - back * dtheta;
      const double px = x - back * step * std::cos(theta), py = y - back * step * std::sin(theta);
      if (back > 0 && !FreeWithClearance(s, px, py, 0.2)) ok = false;
      taken[k] = laser.Scan(*s.world, {px, py, th}, k * dt);
      ptr[k] = &taken[k];
    }
    if (!ok) continue;
    RelocSample sample;
    double rotation = 0;
    sample.image = LaserImage(ptr, image, &rotation);
    sample.x = static_cast<float>(x);
    sample.y = static_cast<float>(y);
    sample.theta = static_cast<float>(WrapAngle(theta + rotation));
    sample.heading = static_cast<float>(theta);
    sample.scene = scene_index;
    out.push_back(std::move(sample));
  }
  return out;
}

void ProgressBar(int epoch, int epochs, int batch, int batches, double loss) {
  constexpr int kWidth = 30;
  const double done = (epoch - 1 + static_cast<double>(batch) / batches) / epochs;
  const int filled = static_cast<int>(done * kWidth);
  std::fprintf(stderr, "\r  epoch %2d/%d [%s%s] %3.0f%%  loss %.4f", epoch, epochs, std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), 100 * done, loss);
  if (batch == batches) std::fprintf(stderr, "\n");
}

struct Trained {
  RelocationNet net;
  std::vector<RelocEpoch> history;
  double seconds = 0;
};

Trained TrainOn(const std::vector<std::unique_ptr<Scene>>& scenes, const LaserImageOptions& image, int samples,
                const RelocTrainOptions& options, bool quiet, double refresh = 0, int modes = 1) {
  std::vector<RelocSample> train, validation;
  std::vector<SceneBounds> bounds;
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < scenes.size(); ++i) {
    auto t = MakeSamples(*scenes[i], static_cast<int>(i), samples, image, options.seed, "train");
    auto v = MakeSamples(*scenes[i], static_cast<int>(i), std::max(50, samples / 10), image, options.seed, "validation");
    train.insert(train.end(), std::make_move_iterator(t.begin()), std::make_move_iterator(t.end()));
    validation.insert(validation.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    bounds.push_back(scenes[i]->bounds);
  }
  if (!quiet) {
    std::fprintf(stderr, "  %zu training and %zu validation samples simulated in %.1f s\n", train.size(),
                 validation.size(), Seconds(start));
  }
  Trained r{RelocationNet(image, bounds, options.seed, modes), {}, 0};
  const auto t0 = std::chrono::steady_clock::now();
  // Refresh: after epoch e, the samples of slot (e - 1) mod (1 / refresh) of every scene
  // are replaced by new ones from their own stream, so the set keeps its size and order.
  const int fresh = static_cast<int>(std::lround(refresh * samples));
  auto renew = [&](int epoch, std::vector<RelocSample>* set) {
    const int slots = std::max(1, samples / std::max(1, fresh));
    const int slot = (epoch - 1) % slots;
    for (size_t i = 0; i < scenes.size(); ++i) {
      auto f = MakeSamples(*scenes[i], static_cast<int>(i), fresh, image, options.seed,
                           "train.epoch" + std::to_string(epoch));
      for (int k = 0; k < fresh; ++k) (*set)[i * samples + static_cast<size_t>(slot) * fresh + k] = std::move(f[k]);
    }
  };
  r.history = r.net.Train(
      std::move(train), validation, options,
      [&](int epoch, int batch, int batches, double loss) {
        if (!quiet) ProgressBar(epoch, options.epochs, batch, batches, loss);
      },
      fresh > 0 ? std::function<void(int, std::vector<RelocSample>*)>(renew)
                : std::function<void(int, std::vector<RelocSample>*)>());
  r.seconds = Seconds(t0);
  return r;
}

// Sites A, B, C, ...: greedy farthest-point picks over the cells with site clearance,
// starting from the one nearest the map centre -- spread over the whole free space.
std::vector<Eigen::Vector2d> Sites(const Scene& s, int count) {
  std::vector<Eigen::Vector2d> candidates;
  for (int cell : s.cells) {
    const int cx = cell % s.grid.width, cy = cell / s.grid.width;
    if (s.field->DistanceM(cx, cy) >= kSiteClearanceM) candidates.push_back(s.grid.CellCentre(cx, cy));
  }
  if (candidates.empty()) throw InputError(s.scenario.file, 0, "no free space with 0.6 m clearance for sites");
  const Eigen::Vector2d centre((s.bounds.x_min + s.bounds.x_max) / 2, (s.bounds.y_min + s.bounds.y_max) / 2);
  std::vector<double> nearest(candidates.size(), INFINITY);
  std::vector<Eigen::Vector2d> sites;
  size_t pick = 0;
  for (size_t i = 0; i < candidates.size(); ++i)
    if ((candidates[i] - centre).norm() < (candidates[pick] - centre).norm()) pick = i;
  while (static_cast<int>(sites.size()) < count) {
    sites.push_back(candidates[pick]);
    for (size_t i = 0; i < candidates.size(); ++i) nearest[i] = std::min(nearest[i], (candidates[i] - sites.back()).norm());
    pick = static_cast<size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
  }
  return sites;
}

std::string SiteName(int site, int scene) {
  std::string n(1, static_cast<char>('A' + site % 26));
  if (site >= 26) n += std::to_string(site / 26);
  return n + "_" + std::to_string(scene + 1);
}

enum Method { kGlobal = 0, kAugmented = 1, kReloNet = 2, kOracle = 3, kMethods = 4 };
const char* kMethodNames[kMethods] = {"Particle filter, global init", "Augmented MCL (alpha_slow/alpha_fast)",
                                      "Relo-Net + particle filter",
                                      "True pose as the seed + particle filter (upper bound)"};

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

// ln 99: against one look-alike of equal prior, a Bayesian decision on the scans puts
// less than 99 % on the truth when the truth's advantage is below this.
const double kUndecidable = std::log(99.0);

bool Within(const PoseEstimate& e, const Eigen::Vector3d& truth) {
  return std::hypot(e.x - truth.x(), e.y - truth.y()) <= 0.5 && std::abs(AngleDiff(e.theta, truth.z())) <= 10 * kPi / 180;
}

// The filter's own scan log-likelihood (LaserMcl::LogLikelihood of each scan's beams)
// summed over the scans from `start`, along the true trajectory moved rigidly so that its
// last pose becomes `end`.
double TrajectoryLogLikelihood(const LaserMcl& mcl, const std::vector<LaserMcl::ScanBeams>& beams,
                               const std::vector<Eigen::Vector3d>& truth, size_t start, const Eigen::Vector3d& end) {
  const Eigen::Vector3d& t_end = truth.back();
  const double turn = AngleDiff(end.z(), t_end.z());
  const Eigen::Rotation2Dd rotate(turn);
  double sum = 0;
  for (size_t k = start; k < beams.size(); ++k) {
    const Eigen::Vector2d p = end.head<2>() + rotate * (truth[k].head<2>() - t_end.head<2>());
    const double ll = mcl.LogLikelihood(beams[k], p.x(), p.y(), WrapAngle(truth[k].z() + turn));
    if (std::isfinite(ll)) sum += ll;
  }
  return sum;
}

// The best TrajectoryLogLikelihood near `end` (pattern search from 5 cm and 0.02 rad
// steps down to 5 mm): the fit of a place, not of one pose on the map's raster.
double BestFitNear(const LaserMcl& mcl, const std::vector<LaserMcl::ScanBeams>& beams,
                   const std::vector<Eigen::Vector3d>& truth, size_t start, Eigen::Vector3d end) {
  double best = TrajectoryLogLikelihood(mcl, beams, truth, start, end);
  Eigen::Vector3d step(0.05, 0.05, 0.02);
  while (step.x() >= 0.005) {
    bool moved = false;
    for (int d = 0; d < 3; ++d) {
      for (double sign : {-1.0, 1.0}) {
        Eigen::Vector3d trial = end;
        trial[d] += sign * step[d];
        const double ll = TrajectoryLogLikelihood(mcl, beams, truth, start, trial);
        if (ll > best) best = ll, end = trial, moved = true;
      }
    }
    if (!moved) step /= 2;
  }
  return best;
}

// How much better the truth's place explains a trial's scans than the place a filter
// ended at, each at its best fit nearby (BestFitNear), in the filter's own likelihood:
// near 0, that likelihood cannot tell the two places apart. Scoring only: it reads the
// truth. Each scan's beams are selected once, not once per pose scored.
double TruthAdvantage(const LaserMcl& mcl, const std::vector<LaserScan>& scans,
                      const std::vector<Eigen::Vector3d>& truth, size_t start, const PoseEstimate& end) {
  std::vector<LaserMcl::ScanBeams> beams(scans.size());
  for (size_t k = start; k < scans.size(); ++k) beams[k] = mcl.Beams(scans[k]);
  return BestFitNear(mcl, beams, truth, start, truth.back()) -
         BestFitNear(mcl, beams, truth, start, Eigen::Vector3d(end.x, end.y, end.theta));
}

struct TrialInput {
  const std::vector<LaserScan>& scans;
  const std::vector<OdomSample>& odom;
  const std::vector<Eigen::Vector3d>& truth;
  double rate_hz;
};

// Runs the laser pipeline (the one `semloc run` runs) over a trial's scans from scan
// `start`. Success: within 0.5 m and 10 degrees for the last second.
TrialOutcome RunTrial(Pipeline* pipeline, const TrialInput& in, size_t start) {
  TrialOutcome out;
  const size_t n = in.scans.size();
  const size_t hold = static_cast<size_t>(std::ceil(in.rate_hz));
  std::vector<char> ok(n, 0);
  for (size_t k = start; k < n; ++k) {
    SensorFrame frame;
    frame.index = static_cast<int64_t>(k);
    frame.t = k / in.rate_hz;
    frame.odom = {in.odom[k]};
    frame.scan = in.scans[k];
    out.last = pipeline->Process(frame).pose;
    ok[k] = Within(out.last, in.truth[k]);
  }
  size_t first_good = n;
  for (size_t k = n; k-- > start && ok[k];) first_good = k;
  out.success = n - first_good >= hold;
  if (first_good < n) out.converged_s = first_good / in.rate_hz;
  if (!out.success) {
    out.ended_within = ok.back();
    if (!out.ended_within) {
      out.truth_advantage = TruthAdvantage(*pipeline->laser_filter(), in.scans, in.truth, start, out.last);
    }
  }
  return out;
}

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

// One trial of one method; the pipeline sees the scans, odometry and nothing else
// (truth only scores it).
TrialOutcome RunMethod(Method m, const Scene& sc, int scene_index, const TrialInput& in, const RelocationNet& net,
                       const MethodSettings& ms, const std::string& stream, CnnStats* cnn) {
  PipelineOptions o = sc.pipeline;
  o.filter.particles = ms.particles;
  o.filter.initial_particles = ms.initial_particles;
  o.filter.seed = DeriveSeed(ms.seed, stream + ".mcl" + std::to_string(m));
  // The protocol's methods differ in augmented MCL only: the scenario's rates
  // (localization.augmented, default 0.001 / 0.1) for that method, none for the others.
  if (m != kAugmented) o.filter.alpha_slow = o.filter.alpha_fast = 0;
  o.relocalizer_predictor = nullptr;
  o.global_init = true;
  const size_t need = static_cast<size_t>(ScansForChannels(net.image_options().channels));
  if (m == kOracle) {
    // What the particle filter makes of a perfect prediction: seeded the same way around
    // the true pose, at the scan a first query would have.
    const Eigen::Vector3d& at = in.truth[need - 1];
    o.global_init = false;
    o.prior_x = at.x(), o.prior_y = at.y(), o.prior_theta = at.z();
    o.prior_sigma_xy = ms.radius_m, o.prior_sigma_theta = ms.half_angle_rad;
    Pipeline pipeline(sc.grid, o);
    return RunTrial(&pipeline, in, need - 1);
  }
  if (m != kReloNet) {
    Pipeline pipeline(sc.grid, o);
    return RunTrial(&pipeline, in, 0);
  }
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
  std::vector<double> inference_ms;
  const Relocalizer::Predictor cnn_predictor = RelocationNetPredictor(net);
  o.relocalizer_predictor = [&](const std::vector<const LaserScan*>& scans) {
    const auto t0 = std::chrono::steady_clock::now();
    RelocPrediction p = cnn_predictor(scans);
    inference_ms.push_back(1000 * Seconds(t0));
    return p;
  };
  Pipeline pipeline(sc.grid, o);
  TrialOutcome out = RunTrial(&pipeline, in, 0);
  const std::optional<Relocalizer::Round>& round = pipeline.last_relocalization();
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
  cnn->strongest_covers += covers(modes[0]);
  cnn->some_covers += std::any_of(modes.begin(), modes.end(), covers);
  cnn->some_covers_position += std::any_of(modes.begin(), modes.end(), [&](const PoseHypothesis& h) {
    return std::hypot(h.x - at.x(), h.y - at.y()) <= ms.radius_m;
  });
  cnn->modes_seeded += static_cast<int>(modes.size());
  return out;
}

// A failed trial by what its scans say: [0] late, [1] at a look-alike, [2] ruled out.
void CountFailure(const TrialOutcome& r, std::array<int, 3>* failed) {
  if (!r.success) ++(*failed)[r.ended_within ? 0 : r.wrong_scene || r.truth_advantage >= kUndecidable ? 2 : 1];
}

// The failed trials of a scene by what their scans say.
void AppendFailures(std::string* t, const std::vector<std::array<int, 3>>& failed) {
  *t += "Failed trials by what the scans say (advantage: the filter's scan log-likelihood summed over the trial at "
        "the truth's place minus at the place the filter ended, the true motion moved there, each at its best fit "
        "within a few cm):\n\n"
        "| Method | Failed | ended within the bound, not for the last second | at a look-alike the scans cannot "
        "rule out (advantage < ln 99) | at a place the scans rule out |\n|---|---|---|---|---|\n";
  for (int m = 0; m < kMethods; ++m) {
    const std::array<int, 3>& f = failed[m];
    AppendF(t, "| %s | %d | %d | %d | %d |\n", kMethodNames[m], f[0] + f[1] + f[2], f[0], f[1], f[2]);
  }
  *t += "\n";
}

// The verifier, when the scene's scenario enables it.
void AppendVerifier(std::string* t, const Scene& sc) {
  if (!sc.pipeline.laser_verifier.enabled) return;
  AppendF(t, "Every filter's modes are verified by scan matching in a sigma_hit %.2f m field (localization.laser.verify, "
             "ModeVerifier).\n\n", sc.pipeline.laser_verifier.sigma_hit_m);
}

// The options beyond the seed's protocol, when they are used.
void AppendProtocol(std::string* t, int queries, int particles, int initial) {
  AppendF(t, "Every trial runs semloc run's laser pipeline on the trial's scans and odometry, with the scenario's "
             "localization options. Relo-Net + PF: the pipeline's relocalizer asks the CNN at %d scan(s) 1 s apart, "
             "and at the last the filter is seeded anew around the modes of all of them carried there by the "
             "odometry (Relocalizer).\n\n", queries);
  if (initial > particles) {
    AppendF(t, "Every filter takes its first scan after each seeding with %d particles and keeps %d of them.\n\n",
            initial, particles);
  }
}

void AppendCnnSummary(std::string* t, CnnStats* c, int threads, const MethodSettings& ms) {
  std::sort(c->inference_ms.begin(), c->inference_ms.end());
  const double median_ms = c->inference_ms.empty() ? 0 : c->inference_ms[c->inference_ms.size() / 2];
  double mp = 0, mr = 0;
  for (double v : c->position_m) mp += v / c->position_m.size();
  for (double v : c->heading_rad) mr += v / c->heading_rad.size();
  AppendF(t, "CNN alone at the trials' first scans: mean position error %.2f m, mean heading error %.3f rad, "
             "scene classified correctly %d/%d (%.1f %%; seed: 98.6 %%); inference %.2f ms median per scan "
             "(laser image + forward pass, %d thread(s); seed: 0.5 s).\n",
          mp, mr, c->scene_right, c->scene_total, 100.0 * c->scene_right / std::max(1, c->scene_total), median_ms,
          threads);
  AppendF(t, "The truth inside the seeding window (%.1f m, +-%.2f rad) of the strongest mode (of the first query in "
             "that scene): %d/%d; of some seeded mode: %d/%d (%.2f modes seeded per trial, weight >= %.2f); within the "
             "radius of some seeded mode, whatever the heading: %d/%d.\n",
          ms.radius_m, ms.half_angle_rad, c->strongest_covers, c->seeded, c->some_covers, c->seeded,
          static_cast<double>(c->modes_seeded) / std::max(1, c->seeded), ms.min_mode_weight,
          c->some_covers_position, c->seeded);
  if (ms.queries > 1) {
    AppendF(t, "The scene by all %d queries' class probabilities together: right in %d/%d.\n", ms.queries, c->seeded,
            c->scene_total);
  }
}

// The scenarios' scenes, which must be the model's scenes in order.
std::vector<std::unique_ptr<Scene>> ScenesOfModel(const std::vector<std::string>& files,
                                                  const std::vector<std::string>& overrides, const RelocationNet& net,
                                                  const std::string& model) {
  auto scenes = LoadScenes(files, overrides);
  if (net.scenes().size() != scenes.size()) {
    throw InputError(model, 0, "the model knows " + std::to_string(net.scenes().size()) + " scene(s), " +
                                   std::to_string(scenes.size()) + " scenario(s) given");
  }
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (net.scenes()[i].name != scenes[i]->scenario.name) {
      throw InputError(model, 0, "scene " + std::to_string(i + 1) + " of the model is '" + net.scenes()[i].name +
                                     "', the scenario given is '" + scenes[i]->scenario.name + "'");
    }
  }
  return scenes;
}

}  // namespace

int RunRelocTrain(const RelocTrainArgs& a) {
  if (!ValidLaserImageChannels(a.channels)) throw InputError("<command line>", 0, "--channels: expected 3, 6, 12 or 18");
  if (a.epochs < 1 || a.samples_per_scene < 1 || a.batch_size < 1) {
    throw InputError("<command line>", 0, "--epochs, --samples and --batch: expected >= 1");
  }
  const auto scenes = LoadScenes(a.scenarios, a.overrides);
  const LaserImageOptions image{a.channels, a.size_px, a.m_per_px, a.canonical};
  RelocTrainOptions options;
  options.epochs = a.epochs;
  options.batch_size = a.batch_size;
  options.learning_rate = a.learning_rate;
  options.beta = a.beta;
  options.threads = a.threads;
  options.seed = a.seed;
  if (a.refresh < 0 || a.refresh > 1) throw InputError("<command line>", 0, "--refresh: expected a share in [0, 1]");
  Trained t = TrainOn(scenes, image, a.samples_per_scene, options, a.quiet, a.refresh, a.modes);
  t.net.Save(a.output);
  std::string csv = "epoch,train_loss,validation_loss,validation_position_error_m,seconds\n";
  Series train_curve{"training loss", {}, {}, {220, 40, 40}}, val_curve{"validation loss", {}, {}, {0, 90, 200}};
  for (const RelocEpoch& e : t.history) {
    AppendF(&csv, "%d,%.6f,%.6f,%.4f,%.2f\n", e.epoch, e.train_loss, e.validation_loss,
            e.validation_position_error_m, e.seconds);
    train_curve.x.push_back(e.epoch), train_curve.y.push_back(e.train_loss);
    val_curve.x.push_back(e.epoch), val_curve.y.push_back(e.validation_loss);
  }
  WriteFileAtomically(a.output + ".loss.csv", csv);
  WriteLinePlotPng(a.output + ".loss.png", {train_curve, val_curve}, "Relocation-Net training", "epoch", "loss");
  if (!a.quiet) {
    const RelocEpoch& last = t.history.back();
    std::printf("semloc reloc train: %zu scene(s), %d channels%s, %d mode(s), %lld parameters, %d epochs in %.1f s "
                "(%d threads)\n",
                scenes.size(), a.channels, a.canonical ? " (canonical frame)" : "", t.net.modes(),
                static_cast<long long>(t.net.parameter_count()), a.epochs, t.seconds, a.threads);
    std::printf("  final training loss %.4f, validation loss %.4f, validation position error %.3f m\n",
                last.train_loss, last.validation_loss, last.validation_position_error_m);
    std::printf("  wrote %s, %s.loss.csv, %s.loss.png\n", a.output.c_str(), a.output.c_str(), a.output.c_str());
  }
  return 0;
}

int RunRelocEval(const RelocEvalArgs& a) {
  if (a.sites < 1 || a.trials < 1 || a.trial_s <= 0 || a.particles < 1 || a.queries < 1) {
    throw InputError("<command line>", 0, "--sites, --trials, --trial-s, --particles and --queries: expected > 0");
  }
  const RelocationNet net = RelocationNet::Load(a.model);
  SetTorchThreads(a.threads);
  const auto scenes = ScenesOfModel(a.scenarios, a.overrides, net, a.model);
  const LaserImageOptions& image = net.image_options();
  std::string t;
  AppendF(&t, "Relocation trials (Table II/III analog): %d sites per scene, %d trials each, rotating in place at "
              "0.5 rad/s for %.0f s; %d particles per filter; success = within 0.5 m and 10 deg over the last second. "
              "Relo-Net seeds within %.1f m and +-%.2f rad of its prediction%s. Model %s (%d channels, %d mode(s)).\n\n",
          a.sites, a.trials, a.trial_s, a.particles, a.seed_radius_m, a.seed_half_angle_rad,
          net.modes() > 1 || a.queries > 1
              ? " (of each mode of weight >= min-mode-weight, particles in proportion to the weights)" : "",
          a.model.c_str(), image.channels, net.modes());
  AppendProtocol(&t, a.queries, a.particles, a.initial_particles);
  CnnStats cnn;
  const MethodSettings settings{a.particles, a.initial_particles, a.seed_radius_m,
                                a.seed_half_angle_rad, a.min_mode_weight, a.queries, a.seed};
  for (size_t si = 0; si < scenes.size(); ++si) {
    const Scene& sc = *scenes[si];
    const double rate = sc.scenario.sensors.laser.rate_hz;
    const auto sites = Sites(sc, a.sites);
    std::vector<std::vector<int>> success(kMethods, std::vector<int>(sites.size(), 0));
    std::vector<std::vector<double>> converged(kMethods);
    std::vector<std::array<int, 3>> failed(kMethods, {0, 0, 0});  // late, undecidable, ruled out
    for (size_t k = 0; k < sites.size(); ++k) {
      for (int j = 0; j < a.trials; ++j) {
        const std::string stream = "reloc.trial." + sc.scenario.name + "." + std::to_string(k) + "." + std::to_string(j);
        Rng rng(a.seed, stream);
        const double theta0 = rng.Uniform(-kPi, kPi);
        const double omega = (j % 2 ? -0.5 : 0.5);
        sim::LaserModel laser(sc.scenario.sensors.laser, rng.Bits());
        sim::OdometrySpec odo_spec = sc.scenario.sensors.odometry;
        sim::OdometryModel odometry(odo_spec, rng.Bits());
        const int n = static_cast<int>(std::lround(a.trial_s * rate));
        std::vector<LaserScan> scans(n);
        std::vector<OdomSample> odom(n);
        std::vector<Eigen::Vector3d> truth(n);
        for (int i = 0; i < n; ++i) {
          const double ti = i / rate;
          truth[i] = {sites[k].x(), sites[k].y(), WrapAngle(theta0 + omega * ti)};
          scans[i] = laser.Scan(*sc.world, truth[i], ti);
          odom[i] = odometry.Step(ti, {0, 0, i == 0 ? 0.0 : omega / rate});
        }
        for (int m = 0; m < kMethods; ++m) {
          const TrialOutcome r = RunMethod(static_cast<Method>(m), sc, static_cast<int>(si), {scans, odom, truth, rate},
                                           net, settings, stream, &cnn);
          success[m][k] += r.success;
          if (r.success) converged[m].push_back(r.converged_s);
          CountFailure(r, &failed[m]);
          if (a.verbose && !r.success) {
            std::fprintf(stderr, "    %s trial %d, %s: truth (%.2f, %.2f, %.2f), ",
                         SiteName(static_cast<int>(k), static_cast<int>(si)).c_str(), j, kMethodNames[m],
                         truth.back().x(), truth.back().y(), truth.back().z());
            if (r.wrong_scene) {
              std::fprintf(stderr, "the CNN classified its scans as another scene's\n");
              continue;
            }
            std::fprintf(stderr, "ended at (%.2f, %.2f, %.2f)", r.last.x, r.last.y, r.last.theta);
            if (r.ended_within) {
              std::fprintf(stderr, ", not held for the last second\n");
            } else {
              std::fprintf(stderr, ", truth's advantage %.1f\n", r.truth_advantage);
            }
          }
        }
      }
      std::fprintf(stderr, "  %s %s: global %d/%d, augmented %d/%d, Relo-Net %d/%d, true-pose seed %d/%d\n",
                   sc.scenario.name.c_str(), SiteName(static_cast<int>(k), static_cast<int>(si)).c_str(),
                   success[0][k], a.trials, success[1][k], a.trials, success[2][k], a.trials, success[3][k], a.trials);
    }
    const char* paper[2][2] = {{"2/140", "139/140"}, {"6/160", "158/160"}};
    AppendF(&t, "Scene %zu: %s\n\n", si + 1, sc.scenario.name.c_str());
    AppendVerifier(&t, sc);
    AppendF(&t, "| Method | Success | paper (env. %s) |", si == 0 ? "I" : "II");
    for (size_t k = 0; k < sites.size(); ++k) AppendF(&t, " %s |", SiteName(static_cast<int>(k), static_cast<int>(si)).c_str());
    AppendF(&t, " mean time to converge (s) |\n|---|---|---|");
    for (size_t k = 0; k < sites.size(); ++k) t += "---|";
    t += "---|\n";
    for (int m = 0; m < kMethods; ++m) {
      int total = 0;
      for (int v : success[m]) total += v;
      const char* ref = m == kAugmented || m == kOracle || si > 1 ? "-" : paper[si][m == kReloNet ? 1 : 0];
      AppendF(&t, "| %s | %d/%zu | %s |", kMethodNames[m], total, sites.size() * a.trials, ref);
      for (int v : success[m]) AppendF(&t, " %d/%d |", v, a.trials);
      double mean = 0;
      for (double c : converged[m]) mean += c / converged[m].size();
      AppendF(&t, converged[m].empty() ? " - |\n" : " %.1f |\n", mean);
    }
    t += "\n";
    AppendFailures(&t, failed);
  }
  AppendCnnSummary(&t, &cnn, a.threads, settings);
  std::fputs(t.c_str(), stdout);
  if (!a.output.empty()) WriteFileAtomically(a.output, t);
  return 0;
}

int RunRelocReplay(const RelocReplayArgs& a) {
  if (a.kidnaps < 1 || a.scans < 2 || a.particles < 1 || a.queries < 1) {
    throw InputError("<command line>", 0, "--kidnaps, --particles, --queries: expected >= 1; --scans: expected >= 2");
  }
  const RelocationNet net = RelocationNet::Load(a.model);
  SetTorchThreads(a.threads);
  const auto scenes = ScenesOfModel(a.scenarios, a.overrides, net, a.model);
  int si = -1;
  for (size_t i = 0; i < scenes.size(); ++i)
    if (scenes[i]->scenario.name == a.scene) si = static_cast<int>(i);
  if (si < 0) throw InputError("<command line>", 0, "--scene: '" + a.scene + "' is not one of the scenarios");
  const Scene& sc = *scenes[si];
  // The dataset's scans, the odometry at each scan, and the poses that score them.
  DatasetReader reader(a.dataset);
  const std::vector<GroundTruthPose> gt = ReadGroundTruth(a.dataset);
  std::vector<LaserScan> scans;
  std::vector<OdomSample> odom;
  std::vector<Eigen::Vector3d> truth;
  std::optional<OdomSample> last_odom;
  SensorFrame f;
  for (size_t k = 0; reader.Next(&f); ++k) {
    if (!f.odom.empty()) last_odom = f.odom.back();
    if (!f.scan || !last_odom) continue;
    if (k >= gt.size()) throw InputError(a.dataset + "/groundtruth.tum", 0, "fewer poses than frames");
    scans.push_back(*f.scan);
    odom.push_back(*last_odom);
    truth.emplace_back(gt[k].position.x(), gt[k].position.y(), gt[k].yaw);
  }
  const int n = static_cast<int>(scans.size());
  if (n < a.scans) throw InputError(a.dataset, 0, "fewer scans (" + std::to_string(n) + ") than --scans");
  const double rate = (n - 1) / std::max(1e-9, scans.back().t - scans.front().t);
  std::string t;
  AppendF(&t, "Relocation on recorded scans (Table II/III form): %s in scene '%s', %d scans at %.2f scans/s; kidnapped "
              "at %d evenly spaced scans, each trial %d scans (%.1f s) from nothing; %d particles per filter; success = "
              "within 0.5 m and 10 deg over the last second. Model %s.\n\n",
          a.dataset.c_str(), a.scene.c_str(), n, rate, a.kidnaps, a.scans, a.scans / rate, a.particles,
          a.model.c_str());
  AppendProtocol(&t, a.queries, a.particles, a.initial_particles);
  AppendVerifier(&t, sc);
  CnnStats cnn;
  const MethodSettings settings{a.particles, a.initial_particles, a.seed_radius_m,
                                a.seed_half_angle_rad, a.min_mode_weight, a.queries, a.seed};
  std::vector<int> success(kMethods, 0);
  std::vector<std::vector<double>> converged(kMethods);
  std::vector<std::array<int, 3>> failed(kMethods, {0, 0, 0});
  for (int j = 0; j < a.kidnaps; ++j) {
    const size_t start = a.kidnaps == 1 ? 0 : static_cast<size_t>(j) * (n - a.scans) / (a.kidnaps - 1);
    const std::vector<LaserScan> s(scans.begin() + start, scans.begin() + start + a.scans);
    const std::vector<OdomSample> o(odom.begin() + start, odom.begin() + start + a.scans);
    const std::vector<Eigen::Vector3d> g(truth.begin() + start, truth.begin() + start + a.scans);
    const std::string stream = "reloc.replay." + a.scene + "." + std::to_string(j);
    for (int m = 0; m < kMethods; ++m) {
      const TrialOutcome r = RunMethod(static_cast<Method>(m), sc, si, {s, o, g, rate}, net, settings, stream, &cnn);
      success[m] += r.success;
      if (r.success) converged[m].push_back(r.converged_s);
      CountFailure(r, &failed[m]);
    }
    std::fprintf(stderr, "\r  kidnap %d/%d at scan %zu", j + 1, a.kidnaps, start);
  }
  std::fprintf(stderr, "\n");
  AppendF(&t, "| Method | Success | mean time to converge (s) |\n|---|---|---|\n");
  for (int m = 0; m < kMethods; ++m) {
    double mean = 0;
    for (double c : converged[m]) mean += c / converged[m].size();
    AppendF(&t, "| %s | %d/%d |", kMethodNames[m], success[m], a.kidnaps);
    AppendF(&t, converged[m].empty() ? " - |\n" : " %.1f |\n", mean);
  }
  t += "\n";
  AppendFailures(&t, failed);
  AppendCnnSummary(&t, &cnn, a.threads, settings);
  std::fputs(t.c_str(), stdout);
  if (!a.output.empty()) WriteFileAtomically(a.output, t);
  return 0;
}

int RunRelocChannels(const RelocChannelsArgs& a) {
  const auto scenes = LoadScenes(a.scenarios, a.overrides);
  std::string t;
  AppendF(&t, "CNN input channels (Table IV/V analog): %d training and %d test samples per scene, %d epochs, "
              "%d threads; error of the CNN alone on the test set.\n\n",
          a.samples_per_scene, a.test_samples_per_scene, a.epochs, a.threads);
  AppendF(&t, "| Input | Scenes | Training time (s) | Training frames | Testing frames | Mean position error (m) |"
              " Mean heading error (rad) | Scene accuracy |\n|---|---|---|---|---|---|---|---|\n");
  for (int channels : a.channels) {
    if (!ValidLaserImageChannels(channels)) throw InputError("<command line>", 0, "--channels: 3, 6, 12 or 18");
    const LaserImageOptions image{channels, 32, 0.5, a.canonical};  // the reloc train defaults
    RelocTrainOptions options;
    options.beta = 0.1;
    options.epochs = a.epochs;
    options.threads = a.threads;
    options.seed = a.seed;
    const auto start = std::chrono::steady_clock::now();
    Trained tr = TrainOn(scenes, image, a.samples_per_scene, options, true);
    const double train_s = Seconds(start);
    double pos = 0, rot = 0;
    int right = 0, n = 0;
    for (size_t i = 0; i < scenes.size(); ++i) {
      for (const RelocSample& s : MakeSamples(*scenes[i], static_cast<int>(i), a.test_samples_per_scene, image,
                                              a.seed, "test")) {
        const RelocPrediction p = tr.net.Predict(s.image, WrapAngle(s.theta - s.heading));
        pos += std::hypot(p.x - s.x, p.y - s.y);
        rot += std::abs(AngleDiff(p.theta, s.heading));
        right += p.scene == s.scene;
        ++n;
      }
    }
    AppendF(&t, "| %d-channel | %zu | %.0f | %zu | %d | %.3f | %.3f | %.1f %% |\n", channels, scenes.size(), train_s,
            scenes.size() * a.samples_per_scene, n, pos / n, rot / n, 100.0 * right / n);
    std::fprintf(stderr, "  %d channels: %.0f s, mean position error %.3f m\n", channels, train_s, pos / n);
  }
  t += "\nSeed (Tables IV/V, 4803/4750 training frames, hours of training): 3-channel 5.543 / 4.540 m, "
       "6-channel 1.920 / 1.87 m, 12-channel 1.900 / 1.845 m, 18-channel 1.912 / 1.834 m.\n";
  std::fputs(t.c_str(), stdout);
  if (!a.output.empty()) WriteFileAtomically(a.output, t);
  return 0;
}

}  // namespace semloc::harness
