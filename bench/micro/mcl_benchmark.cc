// Google Benchmark micro-benchmarks of the pipeline: the semantic MCL's measurement
// update (against particles, observations, map size and threads), IMU and odometry
// prediction, resampling, the Kalman box tracker, spherical RANSAC, and the whole
// classroom (simulation and pipeline). Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "headings.h"
#include "core/angles.h"
#include "localization/frontend/box_tracker.h"
#include "localization/mcl/semantic_mcl.h"
#include "localization/localizer.h"
#include "sim/simulator.h"

namespace semloc {
namespace {

// A square building with `objects` objects at the classroom's density (30 in 20 x 16 m):
// a bigger map is a bigger building, as in a real one.
FloorPlan Map(int objects) {
  FloorPlan p;
  const double side = std::sqrt(objects * (20.0 * 16.0 / 30.0));
  p.walls.push_back({{{0, 0}, {side, 0}, {side, side}, {0, side}, {0, 0}}, 3.0});
  Rng rng(2);
  const char* classes[] = {"door", "window", "board", "table", "chair"};
  for (int i = 0; i < objects; ++i) {
    MapObject o;
    o.class_name = classes[i % 5];
    o.x = rng.Uniform(0, side);
    o.y = rng.Uniform(0, side);
    p.objects.push_back(o);
  }
  return p;
}

// args: particles, observations, map objects, threads
void BM_MclUpdate(benchmark::State& state) {
  const FloorPlan map = Map(static_cast<int>(state.range(2)));
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = static_cast<int>(state.range(0));
  filter.threads = static_cast<int>(state.range(3));
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeUniform();
  std::vector<BearingObservation> z;
  const char* classes[] = {"door", "window", "board", "table", "chair"};
  for (int k = 0; k < state.range(1); ++k) z.push_back({classes[k % 5], -kPi + k * 0.6});
  // Every update starts from uniform weights, as a filter's does after resampling: without
  // the reset, 9 997 of 10 000 weights were exactly 0 after a few iterations (a
  // degenerate filter). And from turned headings, as after a predict (TurnHeadings). The
  // reset and the turn, a fill and a pass over N doubles, are inside the timed region
  // (about 1 % of the update each).
  long iteration = 0;
  for (auto _ : state) {
    mcl.ResetWeights();
    TurnHeadings(mcl.cloud(), iteration++);
    benchmark::DoNotOptimize(mcl.Update(z));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
  state.SetLabel("items = particle-observation evaluations");
}
// Items per CPU second. The rows with 2 threads count the CPU time of every thread
// (MeasureProcessCPUTime); their wall time is the real_time column beside it.
BENCHMARK(BM_MclUpdate)
    ->ArgNames({"particles", "obs", "objects", "threads"})
    // particles
    ->Args({100, 10, 100, 1})->Args({1000, 10, 100, 1})->Args({10000, 10, 100, 1})->Args({100000, 10, 100, 1})
    // observations
    ->Args({10000, 1, 100, 1})->Args({10000, 5, 100, 1})->Args({10000, 20, 100, 1})->Args({10000, 50, 100, 1})
    // map size (objects at constant density)
    ->Args({10000, 10, 10, 1})->Args({10000, 10, 1000, 1})->Args({10000, 10, 10000, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MclUpdate)
    ->ArgNames({"particles", "obs", "objects", "threads"})
    ->Args({10000, 10, 100, 2})->Args({100000, 10, 100, 2})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

void BM_MclPredictOdometry(benchmark::State& state) {
  const FloorPlan map = Map(30);
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = static_cast<int>(state.range(0));
  filter.threads = static_cast<int>(state.range(1));
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeUniform();
  OdomSample a{0, 0, 0, 0}, b{0.05, 0.04, 0.01, 0.02};
  for (auto _ : state) mcl.PredictOdometry(a, b);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
// particles, filter threads: CPU time of both threads, wall time beside it.
BENCHMARK(BM_MclPredictOdometry)
    ->Args({1000, 1})
    ->Args({10000, 1})
    ->Args({100000, 1})
    ->Args({20000, 1})
    ->Args({20000, 2})
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_MclResample(benchmark::State& state) {
  const FloorPlan map = Map(30);
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = static_cast<int>(state.range(0));
  filter.resample_ess_fraction = 1.01;  // always resample
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeUniform();
  const std::vector<BearingObservation> z = {{"door", 0.3}, {"window", -1.2}};
  // Only the resampling is timed, by hand (UseManualTime): the update that makes the
  // weights non-uniform again runs outside, with no PauseTiming/ResumeTiming pair (about
  // 250 ns) inside the timed region.
  for (auto _ : state) {
    mcl.Update(z);  // non-uniform weights
    const auto start = std::chrono::steady_clock::now();
    mcl.ResampleIfNeeded();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MclResample)->Arg(1000)->Arg(10000)->Arg(100000)->UseManualTime();

// args: boxes per frame (each a track after the first frames)
void BM_BoxTracker(benchmark::State& state) {
  EquirectCamera camera;
  BoxTracker tracker(camera, TrackerOptions{});
  const int n = static_cast<int>(state.range(0));
  std::vector<Detection> boxes;
  for (int i = 0; i < n; ++i) boxes.push_back({"chair", 40.0 + i * (1800.0 / n), 480, 40, 60, 0.9});
  const std::vector<std::optional<Eigen::Vector2d>> velocities(n, Eigen::Vector2d(5, 0));
  double t = 0;
  for (auto _ : state) {
    t += 1.0 / 15;
    for (auto& b : boxes) b.u += 0.3;
    tracker.Step(t, boxes, velocities);
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_BoxTracker)->Arg(5)->Arg(20)->Arg(50);

// One frame's IMU predict (13 samples at 200 Hz) of `particles` on `threads` filter threads.
void PredictImu(benchmark::State& state, int particles, int threads) {
  const FloorPlan map = Map(30);
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = particles;
  filter.threads = threads;
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeUniform();
  std::vector<ImuSample> imu;
  for (int i = 1; i <= 13; ++i) imu.push_back({i * 0.005, {0, 0, 0.1}, {0.1, 0, 9.81}});
  for (auto _ : state) mcl.PredictImu(imu, 0, 13 * 0.005);
  state.SetItemsProcessed(state.iterations() * particles);
}
void BM_MclPredictImu(benchmark::State& state) { PredictImu(state, static_cast<int>(state.range(0)), 1); }
BENCHMARK(BM_MclPredictImu)->Arg(2000);
// particles, filter threads: CPU time of both threads, wall time beside it.
void BM_MclPredictImuThreads(benchmark::State& state) {
  PredictImu(state, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
}
BENCHMARK(BM_MclPredictImuThreads)->Args({20000, 1})->Args({20000, 2})->MeasureProcessCPUTime()->UseRealTime();

void BM_SphericalRansac(benchmark::State& state) {
  Rng rng(1);
  std::vector<Eigen::Vector3d> f1, f2;
  for (int i = 0; i < state.range(0); ++i) {
    const Eigen::Vector3d p(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-1, 2));
    f1.push_back(p.normalized());
    f2.push_back(rng.Bernoulli(0.1) ? Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized()
                                    : (p + Eigen::Vector3d(0.05, 0, 0)).normalized());
  }
  for (auto _ : state) benchmark::DoNotOptimize(SphericalRansac(f1, f2, RansacOptions{}, &rng));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SphericalRansac)->Arg(300);

void BM_ClassroomSimulationAndPipeline(benchmark::State& state) {
  const sim::Scenario s = sim::LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/classroom.yaml");
  for (auto _ : state) {
    sim::Simulator simulator(s);
    PipelineOptions options;
    options.filter.particles = 2000;
    const std::unique_ptr<Localizer> localizer = MakeLocalizer(s.world, options);
    SensorFrame f;
    while (simulator.Next(&f)) benchmark::DoNotOptimize(localizer->Process(f));
  }
  state.SetLabel("180 s classroom, 2000 particles, feature points");
}
BENCHMARK(BM_ClassroomSimulationAndPipeline)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace
}  // namespace semloc
