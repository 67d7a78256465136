#include "bench/harness/memory_estimate.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace semloc::harness {
namespace {

// Measured (docs/architecture.md, "Resource bounds"): peak RSS of classroom and
// freiburg_079 runs at two durations and two particle counts, and the dataset files of a
// 30 s classroom and mit_building31 simulation.
constexpr double kResultBytesPerFrame = 1600;   // classroom 30 s vs 180 s: +3.5 MB over 2 250 frames
constexpr double kBytesPerParticle = 120;       // 10^3 vs 10^6 particles: +117 MB
constexpr double kLaserTextPerBeam = 6.1;       // laser.csv
constexpr double kImuTextPerSample = 89;        // imu.csv
constexpr double kOdometryTextPerSample = 38;   // odometry.csv
constexpr double kCameraTextPerFrame = 850;     // detections.csv, frames.csv, groundtruth.tum
constexpr double kFeatureTextPerFrame = 16300;  // features.csv (the classroom's density)
constexpr double kSimBytesPerTextByte = 2.2;    // sim peak RSS 30 s vs 180 s over the text's growth
constexpr double kTruthTextPerFrame = 67;       // groundtruth.tum
constexpr double kTruthBytesPerTextByte = 2.0;  // run --dataset: groundtruth.tum's text and its poses

std::string Size(double bytes) {
  char buf[32];
  if (bytes >= (1ull << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / (1ull << 30));
  } else {
    std::snprintf(buf, sizeof buf, "%.0f MiB", bytes / (1ull << 20));
  }
  return buf;
}

double PipelineFrames(const sim::Scenario& s) {
  const sim::SensorSpecs& k = s.sensors;
  double rate = 0;
  if (k.camera.enabled) rate = std::max(rate, k.camera.rate_hz);
  if (k.laser.enabled) rate = std::max(rate, k.laser.rate_hz);
  return s.duration_s * rate;
}

}  // namespace

double MemoryEstimate::total() const {
  double t = 0;
  for (const auto& [what, bytes] : parts) t += bytes;
  return t;
}

std::string MemoryEstimate::Describe() const {
  std::string text = "about " + Size(total()) + " (";
  for (size_t k = 0; k < parts.size(); ++k) text += (k ? ", " : "") + parts[k].first + " " + Size(parts[k].second);
  return text + ")";
}

MemoryEstimate EstimateRunMemory(const sim::Scenario& s, int particles) {
  return {{{"per-frame results", PipelineFrames(s) * kResultBytesPerFrame},
           {"particles", static_cast<double>(particles) * kBytesPerParticle}}};
}

MemoryEstimate EstimateSimMemory(const sim::Scenario& s, DatasetMeta::Storage storage) {
  const sim::SensorSpecs& k = s.sensors;
  const double t = s.duration_s;
  MemoryEstimate e;
  auto add = [&](const char* what, double text_bytes) {
    if (text_bytes > 0) e.parts.emplace_back(what, text_bytes * kSimBytesPerTextByte);
  };
  if (storage == DatasetMeta::Storage::kBinary) {
    add("ground truth", PipelineFrames(s) * kTruthTextPerFrame);
    return e;
  }
  if (k.camera.enabled) add("camera", t * k.camera.rate_hz * kCameraTextPerFrame);
  if (k.camera.enabled && k.features.enabled) add("feature points", t * k.camera.rate_hz * kFeatureTextPerFrame);
  if (k.imu.enabled) add("IMU", t * k.imu.rate_hz * kImuTextPerSample);
  if (k.odometry.enabled) add("odometry", t * k.odometry.rate_hz * kOdometryTextPerSample);
  if (k.laser.enabled) add("laser", t * k.laser.rate_hz * k.laser.beams * kLaserTextPerBeam);
  return e;
}

MemoryEstimate EstimateReplayMemory(const std::string& dir) {
  // The reader streams the sensor streams (CSV or sensors.bin); what grows is the
  // ground truth, read whole for the evaluator, and the run's per-frame results (a frame
  // per line of groundtruth.tum).
  std::error_code ec;
  const auto truth = std::filesystem::file_size(std::filesystem::path(dir) / "groundtruth.tum", ec);
  const double bytes = ec ? 0.0 : static_cast<double>(truth);
  return {{{"per-frame results", bytes / kTruthTextPerFrame * kResultBytesPerFrame},
           {"ground truth", bytes * kTruthBytesPerTextByte}}};
}

void WarnIfOverBudget(const std::string& command, const MemoryEstimate& e) {
  if (e.total() <= kMemoryBudgetBytes) return;
  std::fprintf(stderr, "warning: %s needs %s -- more than the %s budget this is checked against\n", command.c_str(),
               e.Describe().c_str(), Size(kMemoryBudgetBytes).c_str());
}

}  // namespace semloc::harness
