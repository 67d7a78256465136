// Google Benchmark micro-benchmarks of the laser path: the likelihood-field update of
// the laser MCL, loading a map_server world, and Relocation-Net inference (one thread). Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include "headings.h"
#include "localization/laser/laser_mcl.h"
#include "localization/reloc/relocation_net.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"

namespace semloc {
namespace {

const sim::Scenario& Corridor() {
  static const sim::Scenario s = sim::LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/corridor_symmetric.yaml");
  return s;
}

LaserScan CorridorScan() {
  const sim::CollisionWorld world(Corridor().world);
  sim::LaserModel laser(Corridor().sensors.laser, 1);
  return laser.Scan(world, {9.0, 6.0, 0.3}, 0);
}

// args: particles, beams per scan, threads
void BM_LaserMclUpdate(benchmark::State& state) {
  const OccupancyGrid grid = RasterizeFloorPlan(Corridor().world, 0.05, 0.3);
  FilterOptions f;
  f.particles = static_cast<int>(state.range(0));
  f.threads = static_cast<int>(state.range(2));
  f.alpha_slow = f.alpha_fast = 0;  // as before the options were shared: no injection
  LaserMclOptions o;
  o.max_beams = static_cast<int>(state.range(1));
  LaserMcl mcl(grid, f, o);
  mcl.InitializeUniform();
  const LaserScan scan = CorridorScan();
  long iteration = 0;
  for (auto _ : state) {  // from uniform weights and turned headings every time, as BM_MclUpdate
    mcl.ResetWeights();
    TurnHeadings(mcl.cloud(), iteration++);
    mcl.Update(scan);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));  // beam-particle evaluations
}
// Items per CPU second; the 2-thread rows count every thread's CPU time, wall time beside.
BENCHMARK(BM_LaserMclUpdate)
    ->ArgNames({"particles", "beams", "threads"})
    ->Args({2000, 60, 1})->Args({10000, 60, 1})->Args({100000, 60, 1})->Args({2000, 540, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LaserMclUpdate)
    ->ArgNames({"particles", "beams", "threads"})
    ->Args({10000, 60, 2})->Args({100000, 60, 2})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// A map_server world from disk to Bullet: YAML + image decode, the occupied cells'
// boundaries as walls, the collision mesh. arg: 0 Building 31 (693 x 648), 1 the Stata
// basement (1730 x 1300, RGB).
void BM_LoadMapWorld(benchmark::State& state) {
  const std::string file = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/" +
                           (state.range(0) == 0 ? "mit_building31.yaml" : "mit_stata_basement.yaml");
  size_t walls = 0;
  for (auto _ : state) {
    const sim::Scenario s = sim::LoadScenario(file);
    const sim::CollisionWorld world(s.world);
    walls = s.world.walls.size();
  }
  state.counters["wall_segments"] = static_cast<double>(walls);
}
BENCHMARK(BM_LoadMapWorld)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One scan -> laser image -> CNN forward pass; args: channels, image size (px; the
// window stays 16 m), pose modes.
void BM_ReloNetInference(benchmark::State& state) {
  SetTorchThreads(1);
  const int channels = static_cast<int>(state.range(0)), size = static_cast<int>(state.range(1));
  const RelocationNet net({channels, size, 16.0 / size}, {{"corridor", 0, 30, 0, 12}}, 1,
                          static_cast<int>(state.range(2)));
  const LaserScan scan = CorridorScan();
  std::vector<const LaserScan*> scans(ScansForChannels(channels), &scan);
  for (auto _ : state) benchmark::DoNotOptimize(net.Predict(LaserImage(scans, net.image_options())));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ReloNetInference)
    ->Args({6, 32, 1})
    ->Args({6, 32, 8})
    ->Args({18, 32, 1})
    ->Args({3, 64, 1})
    ->Args({6, 64, 1})
    ->Args({12, 64, 1})
    ->Args({18, 64, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace semloc
