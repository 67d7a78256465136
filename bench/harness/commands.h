// The `semloc` subcommands as library functions, so tests can call them. Each returns
// the process exit code: 0 ok, 2 bad input (nothing written), 1 internal error, 3 an
// `expect:` bound failed (run --check).
#pragma once

#include <string>
#include <vector>

#include "bench/harness/video.h"
#include "core/dataset.h"

namespace semloc::harness {

struct SimArgs {
  std::string scenario;
  std::string output_dir;
  std::vector<std::string> overrides;  // --set key=value
  bool images = false;  // render and write images/NNNNNN.png and detections.png
  bool quiet = false;
  // Where the sensor streams go: CSV files or sensors.bin (docs/dataset-format.md).
  DatasetMeta::Storage format = DatasetMeta::Storage::kCsv;
};
int RunSimCommand(const SimArgs& args);

struct RunArgs {
  std::string scenario;
  std::string output_dir;
  std::vector<std::string> overrides;
  std::string dataset;  // replay a recording instead of simulating
  bool check = false;   // compare against the scenario's expect: block over expect.seeds seeds
  bool quiet = false;
  bool strict = false;  // with dataset: a damaged sample is an error (ReadOptions::strict)
  bool video = false;           // write video.mp4 (bench/harness/video.h)
  bool dump_particles = false;  // write particles.bin, for `semloc video` later
  VideoOptions video_options{};
  // Live: simulate every stream the scenario enables, not only those the pipeline reads
  // (the results are the same bytes; it only costs the time of the unread streams).
  bool simulate_all = false;
  // Read the frames on a thread of their own (core/read_ahead.h); false: the source and
  // the pipeline take turns on one thread (the same bytes either way).
  bool read_ahead = true;
};
int RunPipelineCommand(const RunArgs& args);

// `semloc eval DATASET ESTIMATE.tum`: any trajectory scored with semloc's metrics
// against the dataset's ground truth and kidnap events. Each estimate is paired with
// the ground-truth pose nearest in time (one to one, within max_dt); the estimate's
// companion estimate_covariance.csv (beside it, or `covariance`) gives the covariance,
// the mode mass and the `localized` flags (every frame localized without one). Writes
// metrics.json, errors.csv, the trajectories and plots into `output` when given.
struct EvalArgs {
  std::string dataset, estimate, output, covariance;
  double max_dt_s = 0.01;  // evo's default t_max_diff
  bool quiet = false;
};
int RunEvalCommand(const EvalArgs& args);

// `semloc video RUN_DIR`: RUN_DIR/particles.bin rendered into `output` (RUN_DIR/video.mp4
// when empty).
struct VideoArgs {
  std::string run_dir, output;
  VideoOptions options;
  bool quiet = false;
};
int RunVideoCommand(const VideoArgs& args);

// One live run of a scenario file with --set overrides; every output of `semloc run`
// (metrics.json, trajectories, plots) written into dir. Sweeps run their cells with it.
// Thread-safe: each call owns its simulator and pipeline.
void RunScenarioInto(const std::string& scenario, const std::vector<std::string>& overrides, const std::string& dir);

struct AblateArgs {
  std::string what;  // "feature-points"
  std::string scenario;
  std::vector<std::string> overrides;
  int seeds = 5;
  std::string output;  // optional: write the table as markdown here
};
int RunAblateCommand(const AblateArgs& args);

}  // namespace semloc::harness
