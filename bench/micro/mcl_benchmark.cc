// Google Benchmark micro-benchmarks of the pipeline: the MCL measurement update, IMU
// prediction, resampling, spherical RANSAC, and the whole classroom (simulation and
// pipeline). Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include "localization/core/angles.h"
#include "localization/mcl/semantic_mcl.h"
#include "localization/pipeline.h"
#include "sim/simulator.h"

namespace semloc {
namespace {

FloorPlan Map(int objects) {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {20, 0}, {20, 16}, {0, 16}, {0, 0}}, 3.0});
  Rng rng(2);
  const char* classes[] = {"door", "window", "board", "table", "chair"};
  for (int i = 0; i < objects; ++i) {
    MapObject o;
    o.class_name = classes[i % 5];
    o.x = rng.Uniform(0, 20);
    o.y = rng.Uniform(0, 16);
    p.objects.push_back(o);
  }
  return p;
}

// args: particles, observations, map objects
void BM_MclUpdate(benchmark::State& state) {
  const FloorPlan map = Map(static_cast<int>(state.range(2)));
  MclOptions options;
  options.particles = static_cast<int>(state.range(0));
  SemanticMcl mcl(map, options);
  mcl.InitializeUniform();
  std::vector<BearingObservation> z;
  const char* classes[] = {"door", "window", "board", "table", "chair"};
  for (int k = 0; k < state.range(1); ++k) z.push_back({classes[k % 5], -kPi + k * 0.6});
  for (auto _ : state) benchmark::DoNotOptimize(mcl.Update(z));
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
  state.SetLabel("items = particle-observation evaluations");
}
BENCHMARK(BM_MclUpdate)->Args({2000, 10, 30})->Args({10000, 10, 30})->Args({2000, 50, 30})->Args({2000, 10, 300});

void BM_MclPredictImu(benchmark::State& state) {
  const FloorPlan map = Map(30);
  MclOptions options;
  options.particles = static_cast<int>(state.range(0));
  SemanticMcl mcl(map, options);
  mcl.InitializeUniform();
  std::vector<ImuSample> imu;
  for (int i = 1; i <= 13; ++i) imu.push_back({i * 0.005, {0, 0, 0.1}, {0.1, 0, 9.81}});
  for (auto _ : state) mcl.PredictImu(imu, 0, 13 * 0.005);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MclPredictImu)->Arg(2000);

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
    options.mcl.particles = 2000;
    Pipeline pipeline(s.world, options);
    SensorFrame f;
    while (simulator.Next(&f)) benchmark::DoNotOptimize(pipeline.Process(f));
  }
  state.SetLabel("180 s classroom, 2000 particles, feature points");
}
BENCHMARK(BM_ClassroomSimulationAndPipeline)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace
}  // namespace semloc
