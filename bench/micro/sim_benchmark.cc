// Google Benchmark micro-benchmarks of the simulator: each sensor, a 1000-object
// building, and the whole 3-minute classroom. Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "core/dataset.h"
#include "core/rng.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"

namespace semloc::sim {
namespace {

const Scenario& Classroom() {
  static const Scenario s = LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/classroom.yaml");
  return s;
}

// A 1000-object building: a 100 x 40 m hall with a grid of tables, chairs and boards.
Scenario Building1000() {
  Scenario s = Classroom();
  s.world = FloorPlan{};
  s.world.walls.push_back({{{0, 0}, {100, 0}, {100, 40}, {0, 40}, {0, 0}}, 3.0});
  Rng rng(5);
  const char* classes[] = {"table", "chair", "board", "door", "window"};
  for (int i = 0; i < 1000; ++i) {
    MapObject o;
    o.class_name = classes[i % 5];
    o.x = 1 + (i % 50) * 2.0;
    o.y = 1 + (i / 50) * 2.0;
    o.yaw = rng.Uniform(0, 3.14);
    o.size = {0.6, 0.5, 0.8};
    s.world.objects.push_back(o);
  }
  return s;
}

void BM_CameraDetections(benchmark::State& state) {
  const Scenario& s = Classroom();
  const CollisionWorld world(s.world);
  DetectionNoise noise(s.sensors.camera, s.world, s.classes, 1);
  const Trajectory traj(s.trajectory, s.duration_s);
  int k = 0;
  for (auto _ : state) {
    const MotionState m = traj.At((k++ % 2700) / 15.0);
    benchmark::DoNotOptimize(noise.Apply(VisibleBoxes(s.world, world, s.sensors.camera, m.position, m.yaw), m.t, 0));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frames, 25 objects");
}
BENCHMARK(BM_CameraDetections);

void BM_FeatureObservations(benchmark::State& state) {
  const Scenario& s = Classroom();
  const CollisionWorld world(s.world);
  FeatureCamera cam(s.sensors.features, {s.sensors.camera.width, s.sensors.camera.height},
                    GenerateFeaturePoints(s.world, s.sensors.features, 1), 1);
  const Trajectory traj(s.trajectory, s.duration_s);
  int k = 0;
  for (auto _ : state) {
    const MotionState m = traj.At((k++ % 2700) / 15.0);
    benchmark::DoNotOptimize(cam.Observe(world, m.position, m.yaw));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["points"] = static_cast<double>(cam.points().size());
}
BENCHMARK(BM_FeatureObservations);

void BM_Imu(benchmark::State& state) {
  const Scenario& s = Classroom();
  const Trajectory traj(s.trajectory, s.duration_s);
  ImuModel imu(s.sensors.imu, 1);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(imu.Measure(traj.At((k++ % 36000) / 200.0)));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Imu);

void BM_Odometry(benchmark::State& state) {
  const Scenario& s = Classroom();
  const Trajectory traj(s.trajectory, s.duration_s);
  OdometryModel odo(OdometrySpec{}, 1);
  int k = 0;
  for (auto _ : state) {
    const double t = (k++ % 3600) / 20.0;
    benchmark::DoNotOptimize(odo.Step(t, traj.BodyMotion(t, t + 0.05)));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Odometry);

void BM_LaserScan(benchmark::State& state) {
  const Scenario& s = Classroom();
  const CollisionWorld world(s.world);
  LaserModel laser(LaserSpec{}, 1);
  const Trajectory traj(s.trajectory, s.duration_s);
  int k = 0;
  for (auto _ : state) {
    const MotionState m = traj.At((k++ % 1800) / 10.0);
    benchmark::DoNotOptimize(laser.Scan(world, {m.position.x(), m.position.y(), m.yaw}, m.t));
  }
  state.SetItemsProcessed(state.iterations() * 1081);
  state.SetLabel("items = beams");
}
BENCHMARK(BM_LaserScan);

// Noise-free ranges by each caster (0: Bullet, 1: the exact 2D caster) on the classroom
// (4 walls, 25 objects: 104 segments) and on mit_building31's occupancy-grid walls.
void BM_LaserCaster(benchmark::State& state) {
  const Scenario s = LoadScenario(std::string(SEMLOC_SOURCE_DIR) +
                                  (state.range(1) ? "/scenarios/mit_building31.yaml" : "/scenarios/classroom.yaml"));
  const FloorPlan sensed = SensedWorld(s);
  const CollisionWorld world(sensed);
  const LaserModel laser(s.sensors.laser, 1);
  const Trajectory traj(s.trajectory, s.duration_s);
  const auto caster = state.range(0) ? CollisionWorld::Caster::kPlanar : CollisionWorld::Caster::kBullet;
  int k = 0;
  for (auto _ : state) {
    const MotionState m = traj.At(std::fmod(k++ * 0.1, s.duration_s));
    benchmark::DoNotOptimize(laser.TrueRanges(world, {m.position.x(), m.position.y(), m.yaw}, caster));
  }
  state.SetItemsProcessed(state.iterations() * s.sensors.laser.beams);
  state.SetLabel("items = beams");
}
BENCHMARK(BM_LaserCaster)->ArgNames({"planar", "real_map"})->ArgsProduct({{0, 1}, {0, 1}});

// The camera's lines of sight (0: Bullet for every one, 1: the segment grid first, Bullet
// for what it leaves undecided): from the classroom's walk to each of its 858 feature
// points within 12 m, the point's own object ignored, as FeatureCamera::Observe casts them.
void BM_LineOfSight(benchmark::State& state) {
  const Scenario& s = Classroom();
  const CollisionWorld world(s.world);
  const std::vector<FeaturePoint> points = GenerateFeaturePoints(s.world, s.sensors.features, 1);
  const Trajectory traj(s.trajectory, s.duration_s);
  const auto caster = state.range(0) ? CollisionWorld::Caster::kAuto : CollisionWorld::Caster::kBullet;
  int k = 0;
  int64_t rays = 0;
  for (auto _ : state) {
    const Eigen::Vector3d cam = traj.At((k++ % 2700) / 15.0).position;
    int clear = 0;
    for (const FeaturePoint& p : points) {
      const Eigen::Vector3d d = p.position - cam;
      const double dist = d.norm();
      if (dist > 12 || dist < 0.1) continue;
      const int ignore = p.owner == CollisionWorld::kWall ? CollisionWorld::kIgnoreNone : p.owner;
      clear += world.LineOfSight(cam, cam + d * ((dist - 0.02) / dist), ignore, caster);
      ++rays;
    }
    benchmark::DoNotOptimize(clear);
  }
  state.SetItemsProcessed(rays);
  state.SetLabel("items = rays");
}
BENCHMARK(BM_LineOfSight)->ArgName("grid")->Arg(0)->Arg(1);

void BM_Building1000Objects(benchmark::State& state) {
  const Scenario s = Building1000();
  const CollisionWorld world(s.world);
  DetectionNoise noise(s.sensors.camera, s.world, s.classes, 1);
  int k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d cam(2 + (k % 48) * 2.0 + 1.0, 2 + ((k / 48) % 18) * 2.0 + 1.0, 1.2);
    ++k;
    benchmark::DoNotOptimize(noise.Apply(VisibleBoxes(s.world, world, s.sensors.camera, cam, 0.3), k / 15.0, 0));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("camera frames among 1000 objects");
}
BENCHMARK(BM_Building1000Objects);

void BM_SimulateClassroom(benchmark::State& state) {
  for (auto _ : state) {
    Simulator sim(Classroom());
    SensorFrame f;
    long frames = 0;
    while (sim.Next(&f)) ++frames;
    benchmark::DoNotOptimize(frames);
  }
  state.SetLabel("180 s: camera 15 Hz + features, IMU 200 Hz, laser 10 Hz");
}
BENCHMARK(BM_SimulateClassroom)->Unit(benchmark::kSecond)->Iterations(3);

// The classroom's 3 minutes as `semloc sim` records them (every stream), simulated once.
struct Recording {
  DatasetMeta meta;
  std::vector<SensorFrame> frames;
  std::vector<GroundTruthPose> truth;
};
const Recording& ClassroomRecording() {
  static const Recording r = [] {
    Recording out;
    Simulator sim(Classroom());
    out.meta = sim.Meta();
    for (SensorFrame f; sim.Next(&f);) {
      out.frames.push_back(f);
      out.truth.push_back(sim.truth());
    }
    return out;
  }();
  return r;
}

std::filesystem::path BenchDir(const char* name) {
  return std::filesystem::temp_directory_path() / ("semloc_bench_" + std::to_string(::getpid()) + "_" + name);
}

uintmax_t DirectoryBytes(const std::filesystem::path& dir) {
  uintmax_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file() ? e.file_size() : 0;
  return n;
}

void WriteRecording(const Recording& r, DatasetMeta::Storage storage, const std::filesystem::path& dir) {
  DatasetMeta meta = r.meta;
  meta.storage = storage;
  DatasetWriter writer(meta, Classroom().world, dir.string());
  for (size_t k = 0; k < r.frames.size(); ++k) writer.Add(r.frames[k], r.truth[k]);
  writer.Finish();
}

// Writing the recording: Arg 0 CSV files, 1 sensors.bin. The counter MB is the dataset's
// size on disk.
void BM_DatasetWrite(benchmark::State& state) {
  const Recording& r = ClassroomRecording();
  const auto storage = state.range(0) ? DatasetMeta::Storage::kBinary : DatasetMeta::Storage::kCsv;
  const std::filesystem::path dir = BenchDir("write");
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    WriteRecording(r, storage, dir);
  }
  state.counters["MB"] = static_cast<double>(DirectoryBytes(dir)) / 1e6;
  state.SetLabel(std::string(StorageName(storage)) + ", classroom 180 s, " + std::to_string(r.frames.size()) + " frames");
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DatasetWrite)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime()->MeasureProcessCPUTime();

// Replaying it: every frame through DatasetReader, as `semloc run --dataset` reads it.
void BM_DatasetRead(benchmark::State& state) {
  const Recording& r = ClassroomRecording();
  const auto storage = state.range(0) ? DatasetMeta::Storage::kBinary : DatasetMeta::Storage::kCsv;
  const std::filesystem::path dir = BenchDir("read");
  std::filesystem::remove_all(dir);
  WriteRecording(r, storage, dir);
  for (auto _ : state) {
    DatasetReader reader(dir.string());
    long samples = 0;
    for (SensorFrame f; reader.Next(&f);) samples += static_cast<long>(f.imu.size() + f.camera->features.size());
    benchmark::DoNotOptimize(samples);
  }
  state.SetLabel(std::string(StorageName(storage)) + ", classroom 180 s");
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DatasetRead)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime()->MeasureProcessCPUTime();

}  // namespace
}  // namespace semloc::sim
