#include "bench/harness/reloc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "bench/harness/plot.h"
#include "localization/core/angles.h"
#include "localization/core/csv.h"
#include "localization/core/error.h"
#include "localization/core/rng.h"
#include "localization/laser/laser_mcl.h"
#include "localization/reloc/relocation_net.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc::harness {
namespace {

constexpr double kGridResolutionM = 0.05;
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
    s->grid = RasterizeFloorPlan(s->scenario.world, kGridResolutionM, s->scenario.sensors.laser.height_m);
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
    sample.image = LaserImage(ptr, image);
    sample.x = static_cast<float>(x);
    sample.y = static_cast<float>(y);
    sample.theta = static_cast<float>(theta);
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
                const RelocTrainOptions& options, bool quiet) {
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
  Trained r{RelocationNet(image, bounds, options.seed), {}, 0};
  const auto t0 = std::chrono::steady_clock::now();
  r.history = r.net.Train(train, validation, options, [&](int epoch, int batch, int batches, double loss) {
    if (!quiet) ProgressBar(epoch, options.epochs, batch, batches, loss);
  });
  r.seconds = Seconds(t0);
  return r;
}

}  // namespace

int RunRelocTrain(const RelocTrainArgs& a) {
  if (!ValidLaserImageChannels(a.channels)) throw InputError("<command line>", 0, "--channels: expected 3, 6, 12 or 18");
  if (a.epochs < 1 || a.samples_per_scene < 1 || a.batch_size < 1) {
    throw InputError("<command line>", 0, "--epochs, --samples and --batch: expected >= 1");
  }
  const auto scenes = LoadScenes(a.scenarios, a.overrides);
  const LaserImageOptions image{a.channels, a.size_px, a.m_per_px};
  RelocTrainOptions options;
  options.epochs = a.epochs;
  options.batch_size = a.batch_size;
  options.learning_rate = a.learning_rate;
  options.threads = a.threads;
  options.seed = a.seed;
  Trained t = TrainOn(scenes, image, a.samples_per_scene, options, a.quiet);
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
    std::printf("semloc reloc train: %zu scene(s), %d channels, %lld parameters, %d epochs in %.1f s (%d threads)\n",
                scenes.size(), a.channels, static_cast<long long>(t.net.parameter_count()), a.epochs, t.seconds,
                a.threads);
    std::printf("  final training loss %.4f, validation loss %.4f, validation position error %.3f m\n",
                last.train_loss, last.validation_loss, last.validation_position_error_m);
    std::printf("  wrote %s, %s.loss.csv, %s.loss.png\n", a.output.c_str(), a.output.c_str(), a.output.c_str());
  }
  return 0;
}

}  // namespace semloc::harness

namespace semloc::harness {
int RunRelocEval(const RelocEvalArgs&) { throw InputError("<command line>", 0, "reloc eval: not yet"); }
int RunRelocChannels(const RelocChannelsArgs&) { throw InputError("<command line>", 0, "reloc channels: not yet"); }
}  // namespace semloc::harness
