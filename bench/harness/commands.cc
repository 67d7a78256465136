#include "bench/harness/commands.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bench/harness/plot.h"
#include "localization/core/dataset.h"
#include "localization/core/error.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"

namespace semloc::harness {
namespace fs = std::filesystem;

int RunSimCommand(const SimArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  sim::Scenario scenario = sim::LoadScenario(args.scenario, args.overrides);
  sim::Simulator simulator(scenario);
  DatasetWriter writer(simulator.Meta(), scenario.world);
  for (const KidnapEvent& e : simulator.trajectory().kidnaps()) writer.AddEvent(e);
  SensorFrame frame;
  long frames = 0, detections = 0, features = 0, imu = 0, odom = 0, scans = 0;
  Track truth{"ground truth", {}, {0, 90, 200}};
  while (simulator.Next(&frame)) {
    writer.Add(frame, simulator.truth());
    ++frames;
    imu += static_cast<long>(frame.imu.size());
    odom += static_cast<long>(frame.odom.size());
    scans += frame.scan ? 1 : 0;
    if (frame.camera) {
      detections += static_cast<long>(frame.camera->detections.size());
      features += static_cast<long>(frame.camera->features.size());
    }
    truth.xy.push_back(simulator.truth().position.head<2>());
  }
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  writer.Write(args.output_dir);
  WriteFloorPlanPng((fs::path(args.output_dir) / "floorplan.png").string(), scenario.world, {truth},
                    scenario.name + " (" + std::to_string(scenario.world.objects.size()) + " objects)");
  if (!args.quiet) {
    std::printf("semloc sim: %s, seed %llu, %.1f s simulated in %.2f s\n", scenario.name.c_str(),
                static_cast<unsigned long long>(scenario.seed), scenario.duration_s, sim_s);
    std::printf("  frames %ld (%.1f Hz)  detections %ld (%.2f / frame)  features %ld (%.1f / frame)\n", frames,
                simulator.frame_rate_hz(), detections, frames ? double(detections) / frames : 0.0, features,
                frames ? double(features) / frames : 0.0);
    std::printf("  imu samples %ld  odometry samples %ld  laser scans %ld  kidnaps %zu\n", imu, odom, scans,
                simulator.trajectory().kidnaps().size());
    std::printf("  wrote %s/ (docs/dataset-format.md) and %s/floorplan.png\n", args.output_dir.c_str(),
                args.output_dir.c_str());
  }
  return 0;
}

}  // namespace semloc::harness
