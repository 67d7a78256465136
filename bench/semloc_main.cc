// The semloc command: simulate scenarios, run the localization pipeline on them,
// ablate and benchmark. Only this file decides exit codes.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <cstdio>
#include <exception>

#include "bench/harness/bench_plot.h"
#include "bench/harness/commands.h"
#include "bench/harness/maps.h"
#include "bench/harness/reloc.h"
#include "bench/harness/sweep.h"
#include "core/error.h"

int main(int argc, char** argv) {
  // Keep freed frame-sized buffers (images, AKAZE's scale space: megabytes per frame)
  // in the heap instead of glibc's default of unmapping and re-faulting them every
  // frame: measured on classroom_images, AKAZE 26.2 -> 11.1 ms per frame, system time
  // 4.4 -> 0.4 s (docs/performance.md).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"semloc: simulation-and-benchmark harness for indoor localization"};
  app.require_subcommand(1);

  semloc::harness::SimArgs sim;
  CLI::App* sim_cmd = app.add_subcommand("sim", "simulate a scenario and write a recorded dataset");
  sim_cmd->add_option("scenario", sim.scenario, "scenario YAML file")->required();
  sim_cmd->add_option("-o,--output", sim.output_dir, "output dataset directory")->required();
  sim_cmd->add_option("--set", sim.overrides, "override a scenario key: section.key=value");
  sim_cmd->add_flag("--images", sim.images,
                    "render the camera's equirectangular images (sensors.images, default 1024x512) and write "
                    "them as images/NNNNNN.png, with detections.png showing one frame's boxes");
  sim_cmd->add_flag("-q,--quiet", sim.quiet, "print nothing on success");

  semloc::harness::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "run the localization pipeline on a scenario (or a recorded dataset)");
  run_cmd->add_option("scenario", run.scenario, "scenario YAML file")->required();
  run_cmd->add_option("-o,--output", run.output_dir, "output directory")->required();
  run_cmd->add_option("--set", run.overrides, "override a scenario key: section.key=value");
  run_cmd->add_option("--dataset", run.dataset, "replay this recorded dataset instead of simulating");
  run_cmd->add_flag("--check", run.check, "check the scenario's expect: bounds (exit 3 when one fails)");
  run_cmd->add_flag("-q,--quiet", run.quiet, "print no summary");

  semloc::harness::AblateArgs ablate;
  CLI::App* ablate_cmd = app.add_subcommand("ablate", "ablation tables (the seeds' tables)");
  ablate_cmd->add_option("what", ablate.what,
                         "feature-points (seed 1 Table I: with and without feature points) or features (AKAZE vs "
                         "ORB vs synthetic)")
      ->required();
  ablate_cmd->add_option("scenario", ablate.scenario, "scenario YAML file")->required();
  ablate_cmd->add_option("--seeds", ablate.seeds, "number of seeds (default 5)");
  ablate_cmd->add_option("--set", ablate.overrides, "override a scenario key");
  ablate_cmd->add_option("-o,--output", ablate.output, "also write the table (markdown) to this file");

  CLI::App* reloc_cmd = app.add_subcommand("reloc", "Relocation-Net from 2D laser (seed 2): train, eval, channels");
  reloc_cmd->require_subcommand(1);
  semloc::harness::RelocTrainArgs train;
  CLI::App* train_cmd = reloc_cmd->add_subcommand("train", "simulate training data and train the CNN");
  train_cmd->add_option("scenarios", train.scenarios, "scenario YAML files (one scene each)")->required();
  train_cmd->add_option("-o,--output", train.output, "model file to write")->required();
  train_cmd->add_option("--set", train.overrides, "override a scenario key (every scenario)");
  train_cmd->add_option("--samples", train.samples_per_scene, "training samples per scene (default 15000)");
  train_cmd->add_option("--epochs", train.epochs, "epochs (default 18)");
  train_cmd->add_option("--channels", train.channels, "input channels: 3, 6, 12 or 18 (default 6)");
  train_cmd->add_option("--size", train.size_px, "input image size in pixels (default 32)");
  train_cmd->add_option("--m-per-px", train.m_per_px, "metres per pixel (default 0.5)");
  train_cmd->add_option("--batch", train.batch_size, "mini-batch size (default 32)");
  train_cmd->add_option("--lr", train.learning_rate, "Adam learning rate (default 1e-3)");
  train_cmd->add_option("--beta", train.beta, "weight of the orientation error in the loss (default 0.1)");
  train_cmd->add_flag("--canonical", train.canonical,
                      "draw scans turned by their dominant wall direction (mod 90 deg; not in the seed)");
  train_cmd->add_option("--refresh", train.refresh,
                        "share of the training samples replaced by new simulations after each epoch (default 0)");
  train_cmd->add_option("--modes", train.modes,
                        "pose modes: 1 = the seed's regressor, K > 1 = K weighted modes (winner-takes-all head; default 1)");
  train_cmd->add_option("--threads", train.threads, "libtorch threads (default 2)");
  train_cmd->add_option("--seed", train.seed, "seed of the samples and the weights (default 1)");
  train_cmd->add_flag("-q,--quiet", train.quiet, "no progress bar or summary");

  semloc::harness::RelocEvalArgs eval;
  CLI::App* eval_cmd = reloc_cmd->add_subcommand("eval", "Table II/III analog: relocation trials at sites");
  eval_cmd->add_option("scenarios", eval.scenarios, "scenario YAML files (the model's scenes)")->required();
  eval_cmd->add_option("--model", eval.model, "model file from semloc reloc train")->required();
  eval_cmd->add_option("--set", eval.overrides, "override a scenario key (every scenario)");
  eval_cmd->add_option("--sites", eval.sites, "sites per scene (default 14)");
  eval_cmd->add_option("--trials", eval.trials, "trials per site and method (default 10)");
  eval_cmd->add_option("--trial-s", eval.trial_s, "seconds of rotating in place per trial (default 15)");
  eval_cmd->add_option("--particles", eval.particles, "particles of every filter (default 5000)");
  eval_cmd->add_option("--initial-particles", eval.initial_particles,
                       "every filter takes its first scan with this many, then keeps --particles (default: no more)");
  eval_cmd->add_option("--radius", eval.seed_radius_m, "Relo-Net seeding radius, m (default 2)");
  eval_cmd->add_option("--half-angle", eval.seed_half_angle_rad, "Relo-Net seeding half angle, rad (default 0.5)");
  eval_cmd->add_option("--min-mode-weight", eval.min_mode_weight,
                       "K-mode models: seed around every mode at least this heavy (default 0.05)");
  eval_cmd->add_option("--queries", eval.queries,
                       "ask the CNN at this many scans 1 s apart and seed around all their modes (default 1)");
  eval_cmd->add_option("--seed", eval.seed, "seed of the trials (default 1)");
  eval_cmd->add_option("-o,--output", eval.output, "also write the tables (markdown) to this file");
  eval_cmd->add_flag("-v,--verbose", eval.verbose, "print each failed trial's true and final pose");

  semloc::harness::RelocReplayArgs replay;
  CLI::App* replay_cmd = reloc_cmd->add_subcommand("replay", "relocation on a recorded dataset's (real) scans, kidnapped at evenly spaced scans");
  replay_cmd->add_option("dataset", replay.dataset, "dataset directory (e.g. from semloc import carmen)")->required();
  replay_cmd->add_option("scenarios", replay.scenarios, "scenario YAML files (the model's scenes)")->required();
  replay_cmd->add_option("--scene", replay.scene, "name of the scenario the dataset was recorded in")->required();
  replay_cmd->add_option("--model", replay.model, "model file from semloc reloc train")->required();
  replay_cmd->add_option("--set", replay.overrides, "override a scenario key (every scenario)");
  replay_cmd->add_option("--kidnaps", replay.kidnaps, "evenly spaced kidnaps (default 20)");
  replay_cmd->add_option("--scans", replay.scans, "scans per trial (default 45)");
  replay_cmd->add_option("--particles", replay.particles, "particles of every filter (default 5000)");
  replay_cmd->add_option("--initial-particles", replay.initial_particles,
                         "every filter takes its first scan with this many, then keeps --particles (default: no more)");
  replay_cmd->add_option("--radius", replay.seed_radius_m, "Relo-Net seeding radius, m (default 2)");
  replay_cmd->add_option("--half-angle", replay.seed_half_angle_rad, "Relo-Net seeding half angle, rad (default 0.5)");
  replay_cmd->add_option("--min-mode-weight", replay.min_mode_weight,
                         "K-mode models: seed around every mode at least this heavy (default 0.05)");
  replay_cmd->add_option("--queries", replay.queries,
                         "ask the CNN at this many scans 1 s apart and seed around all their modes (default 1)");
  replay_cmd->add_option("--seed", replay.seed, "seed of the filters (default 1)");
  replay_cmd->add_option("-o,--output", replay.output, "also write the table (markdown) to this file");

  semloc::harness::RelocChannelsArgs channels;
  CLI::App* channels_cmd = reloc_cmd->add_subcommand("channels", "Table IV/V analog: CNN error against input channels");
  channels_cmd->add_option("scenarios", channels.scenarios, "scenario YAML files")->required();
  channels_cmd->add_option("--set", channels.overrides, "override a scenario key (every scenario)");
  channels_cmd->add_option("--samples", channels.samples_per_scene, "training samples per scene (default 6000)");
  channels_cmd->add_option("--test-samples", channels.test_samples_per_scene, "test samples per scene (default 1000)");
  channels_cmd->add_option("--epochs", channels.epochs, "epochs per model (default 8)");
  channels_cmd->add_flag("--canonical", channels.canonical, "canonical-frame inputs (see reloc train)");
  channels_cmd->add_option("--threads", channels.threads, "libtorch threads (default 2)");
  channels_cmd->add_option("--seed", channels.seed, "seed (default 1)");
  channels_cmd->add_option("-o,--output", channels.output, "also write the table (markdown) to this file");

  CLI::App* map_cmd = app.add_subcommand("map", "ROS map_server maps: export a scenario's, build one from a dataset");
  map_cmd->require_subcommand(1);
  semloc::harness::MapExportArgs map_export;
  CLI::App* export_cmd = map_cmd->add_subcommand("export", "write a scenario's world as a map_server map (PGM + YAML)");
  export_cmd->add_option("scenario", map_export.scenario, "scenario YAML file")->required();
  export_cmd->add_option("-o,--output", map_export.output, "FILE.yaml to write (FILE.pgm beside it)")->required();
  export_cmd->add_option("--set", map_export.overrides, "override a scenario key");
  export_cmd->add_option("--resolution", map_export.resolution_m, "m per cell for floor-plan worlds (default 0.05)");
  export_cmd->add_flag("-q,--quiet", map_export.quiet, "print nothing on success");
  semloc::harness::MapBuildArgs map_build;
  CLI::App* build_cmd = map_cmd->add_subcommand("build", "occupancy-grid mapping with known poses from a dataset's laser");
  build_cmd->add_option("dataset", map_build.dataset, "dataset directory (semloc sim or semloc import carmen)")->required();
  build_cmd->add_option("-o,--output", map_build.output, "FILE.yaml to write (FILE.pgm beside it)")->required();
  build_cmd->add_option("--resolution", map_build.resolution_m, "m per cell (default 0.05)");
  build_cmd->add_option("--max-range", map_build.max_range_m, "use returns up to this range, m (default 30)");
  build_cmd->add_flag("-q,--quiet", map_build.quiet, "print nothing on success");

  CLI::App* import_cmd = app.add_subcommand("import", "convert a real recording to semloc's dataset format");
  import_cmd->require_subcommand(1);
  semloc::harness::ImportCarmenArgs carmen;
  CLI::App* carmen_cmd = import_cmd->add_subcommand("carmen", "a CARMEN log (FLASER, ODOM, PARAM; plain or .gz)");
  carmen_cmd->add_option("log", carmen.log, "LOG or LOG.gz")->required();
  carmen_cmd->add_option("-o,--output", carmen.output, "dataset directory to write")->required();
  carmen_cmd->add_option("--angle-min", carmen.angle_min_deg, "first beam's angle, deg (default -90)");
  carmen_cmd->add_option("--angle-increment", carmen.angle_increment_deg, "between beams, deg (default 0.5)");
  carmen_cmd->add_option("--range-max", carmen.range_max_m,
                         "no-return at or beyond this, m (default: PARAM robot_front_laser_max, else 80)");
  carmen_cmd->add_option("--seed", carmen.seed, "seed of simulated odometry (default 1)");
  carmen_cmd->add_flag("-q,--quiet", carmen.quiet, "print nothing on success");

  semloc::harness::SweepArgs sweep;
  std::string shard;
  CLI::App* sweep_cmd = app.add_subcommand("sweep", "ablation sweep: options x scenarios x seeds (docs/scale-out.md)");
  sweep_cmd->add_option("sweep", sweep.sweep, "sweep YAML file");
  sweep_cmd->add_option("-o,--output", sweep.output, "output directory (finished cells are kept and skipped)");
  sweep_cmd->add_option("-j,--jobs", sweep.jobs, "cells at once (default: the machine's cores)");
  sweep_cmd->add_option("--shard", shard, "run the cells with index % N == I (I/N, 0 <= I < N)");
  sweep_cmd->add_flag("--list", sweep.list, "validate the sweep and print its cells; run nothing");
  sweep_cmd->add_flag("-q,--quiet", sweep.quiet, "no progress bar or summary");
  semloc::harness::SweepMergeArgs merge;
  CLI::App* merge_cmd = sweep_cmd->add_subcommand("merge", "join shard directories into one sweep directory");
  merge_cmd->add_option("shards", merge.shards, "shard output directories")->required();
  merge_cmd->add_option("-o,--output", merge.output, "merged output directory")->required();
  merge_cmd->add_flag("-q,--quiet", merge.quiet, "print nothing on success");

  std::string bench_json, bench_out;
  CLI::App* bench_cmd = app.add_subcommand("bench-plot", "plot micro-benchmark JSON: cost against particles, observations, map size");
  bench_cmd->add_option("json", bench_json, "semloc_micro_benchmarks --benchmark_out=FILE --benchmark_out_format=json")->required();
  bench_cmd->add_option("-o,--output", bench_out, "directory for the PNGs")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (sim_cmd->parsed()) return semloc::harness::RunSimCommand(sim);
    if (run_cmd->parsed()) return semloc::harness::RunPipelineCommand(run);
    if (ablate_cmd->parsed()) return semloc::harness::RunAblateCommand(ablate);
    if (train_cmd->parsed()) return semloc::harness::RunRelocTrain(train);
    if (eval_cmd->parsed()) return semloc::harness::RunRelocEval(eval);
    if (channels_cmd->parsed()) return semloc::harness::RunRelocChannels(channels);
    if (replay_cmd->parsed()) return semloc::harness::RunRelocReplay(replay);
    if (bench_cmd->parsed()) return semloc::harness::RunBenchPlot(bench_json, bench_out);
    if (merge_cmd->parsed()) return semloc::harness::RunSweepMerge(merge);
    if (sweep_cmd->parsed()) {
      if (sweep.sweep.empty() || (sweep.output.empty() && !sweep.list)) {
        throw semloc::InputError("<command line>", 0, "semloc sweep SWEEP.yaml -o DIR (or semloc sweep merge)");
      }
      if (!shard.empty()) semloc::harness::ParseShard(shard, &sweep);
      return semloc::harness::RunSweep(sweep);
    }
    if (export_cmd->parsed()) return semloc::harness::RunMapExport(map_export);
    if (build_cmd->parsed()) return semloc::harness::RunMapBuild(map_build);
    if (carmen_cmd->parsed()) return semloc::harness::RunImportCarmen(carmen);
  } catch (const semloc::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
