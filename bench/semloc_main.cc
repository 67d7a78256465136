// The semloc command: simulate scenarios, run the localization pipeline on them,
// ablate and benchmark. Only this file decides exit codes.
#include <CLI/CLI.hpp>
#include <malloc.h>
#include <signal.h>

#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <map>
#include <vector>

#include "bench/harness/bench_plot.h"
#include "bench/harness/report.h"
#include "bench/harness/commands.h"
#include "bench/harness/maps.h"
#include "bench/harness/reloc.h"
#include "bench/harness/sweep.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "core/output_files.h"

namespace {

// `--set key.path=value`, repeatable: one value per occurrence, so that the positional
// arguments after it stay positional (`semloc run --set seed=2 X.yaml -o D`).
void AddSet(CLI::App* command, std::vector<std::string>* overrides, const std::string& what) {
  command->add_option("--set", *overrides, what + ": section.key=value (repeatable)")->allow_extra_args(false);
}

// `--format csv|binary`: where a written dataset's sensor streams go.
void AddFormat(CLI::App* command, semloc::DatasetMeta::Storage* format) {
  static const std::map<std::string, semloc::DatasetMeta::Storage> kNames = {
      {"csv", semloc::DatasetMeta::Storage::kCsv}, {"binary", semloc::DatasetMeta::Storage::kBinary}};
  command
      ->add_option("--format", *format,
                   "sensor streams as CSV files (readable) or as one chunked, compressed sensors.bin (for long "
                   "recordings; docs/dataset-format.md)")
      ->transform(CLI::CheckedTransformer(kNames, CLI::ignore_case))
      ->default_str("csv");
}

// A seed is an unsigned 64-bit integer: "-1" would otherwise wrap to 2^64 - 1.
CLI::Validator SeedValidator() {
  return CLI::Validator(
      [](std::string& value) {
        return !value.empty() && value[0] == '-' ? "expected a seed, an integer >= 0, found " + value : std::string();
      },
      "", "seed");
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed frame-sized buffers (images, AKAZE's scale space: megabytes per frame)
  // in the heap instead of glibc's default of unmapping and re-faulting them every
  // frame: measured on classroom_images, AKAZE 26.2 -> 11.1 ms per frame, system time
  // 4.4 -> 0.4 s (docs/performance.md).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // A file over `ulimit -f` is a write error (EFBIG) that semloc reports and cleans up
  // after, not a SIGXFSZ that kills it with its temporaries left behind.
  signal(SIGXFSZ, SIG_IGN);
  // SIGINT / SIGTERM: stop at the next frame or cell, clean up, exit 130 (core/interrupt.h).
  semloc::InstallInterruptHandlers();
  {
    std::string command_line;
    for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
    semloc::SetOutputCommandLine(command_line);  // recorded in each output directory's marker
  }
  CLI::App app{"semloc: simulation-and-benchmark harness for indoor localization"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "semloc " SEMLOC_VERSION);
  // Help prints each option's default from its Args struct, the one place it is written.
  app.option_defaults()->always_capture_default();

  semloc::harness::SimArgs sim;
  CLI::App* sim_cmd = app.add_subcommand("sim", "simulate a scenario and write a recorded dataset");
  sim_cmd->add_option("scenario", sim.scenario, "scenario YAML file")->required();
  sim_cmd->add_option("-o,--output", sim.output_dir, "output dataset directory")->required();
  AddSet(sim_cmd, &sim.overrides, "override a scenario key");
  sim_cmd->add_flag("--images", sim.images,
                    "render the camera's equirectangular images (sensors.images, default 1024x512) and write "
                    "them as images/NNNNNN.png, with detections.png showing one frame's boxes");
  AddFormat(sim_cmd, &sim.format);
  sim_cmd->add_flag("-q,--quiet", sim.quiet, "print nothing on success");

  semloc::harness::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "run the localization pipeline on a scenario (or a recorded dataset)");
  run_cmd->add_option("scenario", run.scenario, "scenario YAML file")->required();
  run_cmd->add_option("-o,--output", run.output_dir, "output directory")->required();
  AddSet(run_cmd, &run.overrides, "override a scenario key");
  run_cmd->add_option("--dataset", run.dataset, "replay this recorded dataset instead of simulating");
  run_cmd->add_flag("--check", run.check, "check the scenario's expect: bounds (exit 3 when one fails)");
  run_cmd->add_flag("--video", run.video, "write video.mp4: the cloud, estimate, truth, rays, camera frame, error");
  run_cmd->add_flag("--dump-particles", run.dump_particles, "write particles.bin for semloc video");
  run_cmd->add_flag("--simulate-all", run.simulate_all,
                    "simulate every sensor the scenario enables, not only those the pipeline reads (same results)");
  run_cmd->add_flag("!--no-read-ahead", run.read_ahead,
                    "simulate (or read) and localize in turn on one thread, not on two (same results)");
  run_cmd->add_option("--video-particles", run.video_options.particles, "particles kept per recorded frame")
      ->capture_default_str();
  run_cmd->add_option("--video-fps", run.video_options.fps, "video frames per second")->capture_default_str();
  run_cmd->add_option("--video-duration", run.video_options.duration_s, "the video's length in s (0: real time)")
      ->capture_default_str();
  run_cmd->add_flag("-q,--quiet", run.quiet, "print no summary");
  run_cmd->add_flag("--strict", run.strict,
                    "with --dataset: a damaged sample is an error naming file and line (default: skipped and counted)");

  semloc::harness::AblateArgs ablate;
  CLI::App* ablate_cmd = app.add_subcommand("ablate", "ablation tables (the seeds' tables)");
  ablate_cmd->add_option("what", ablate.what,
                         "feature-points (seed 1 Table I: with and without feature points) or features (AKAZE vs "
                         "ORB vs synthetic)")
      ->required();
  ablate_cmd->add_option("scenario", ablate.scenario, "scenario YAML file")->required();
  ablate_cmd->add_option("--seeds", ablate.seeds, "number of seeds");
  AddSet(ablate_cmd, &ablate.overrides, "override a scenario key");
  ablate_cmd->add_option("-o,--output", ablate.output, "also write the table (markdown) to this file");

  CLI::App* reloc_cmd = app.add_subcommand("reloc", "Relocation-Net from 2D laser (seed 2): train, eval, channels");
  reloc_cmd->require_subcommand(1);
  semloc::harness::RelocTrainArgs train;
  CLI::App* train_cmd = reloc_cmd->add_subcommand("train", "simulate training data and train the CNN");
  train_cmd->add_option("scenarios", train.scenarios, "scenario YAML files (one scene each)")->required();
  train_cmd->add_option("-o,--output", train.output, "model file to write")->required();
  AddSet(train_cmd, &train.overrides, "override a scenario key (every scenario)");
  train_cmd->add_option("--samples", train.samples_per_scene, "training samples per scene");
  train_cmd->add_option("--epochs", train.epochs, "epochs");
  train_cmd->add_option("--channels", train.channels, "input channels: 3, 6, 12 or 18");
  train_cmd->add_option("--size", train.size_px, "input image size in pixels");
  train_cmd->add_option("--m-per-px", train.m_per_px, "metres per pixel");
  train_cmd->add_option("--batch", train.batch_size, "mini-batch size");
  train_cmd->add_option("--lr", train.learning_rate, "Adam learning rate");
  train_cmd->add_option("--beta", train.beta, "weight of the orientation error in the loss");
  train_cmd->add_flag("--canonical", train.canonical,
                      "draw scans turned by their dominant wall direction (mod 90 deg; not in the seed)");
  train_cmd->add_option("--refresh", train.refresh,
                        "share of the training samples replaced by new simulations after each epoch");
  train_cmd->add_option("--modes", train.modes,
                        "pose modes: 1 = the seed's regressor, K > 1 = K weighted modes (winner-takes-all head)");
  train_cmd->add_option("--threads", train.threads, "libtorch threads");
  train_cmd->add_option("--seed", train.seed, "seed of the samples and the weights")->check(SeedValidator());
  train_cmd->add_flag("-q,--quiet", train.quiet, "no progress bar or summary");

  semloc::harness::RelocEvalArgs eval;
  CLI::App* eval_cmd = reloc_cmd->add_subcommand("eval", "Table II/III analog: relocation trials at sites");
  eval_cmd->add_option("scenarios", eval.scenarios, "scenario YAML files (the model's scenes)")->required();
  CLI::Option* eval_model = eval_cmd->add_option("--model", eval.model, "model file from semloc reloc train");
  CLI::Option* eval_baselines = eval_cmd->add_flag(
      "--baselines", eval.baselines_only,
      "only the two baselines (global initialisation, augmented MCL): no model, no Relo-Net or true-pose rows");
  eval_model->excludes(eval_baselines);
  AddSet(eval_cmd, &eval.overrides, "override a scenario key (every scenario)");
  eval_cmd->add_option("--sites", eval.sites, "sites per scene");
  eval_cmd->add_option("--trials", eval.trials, "trials per site and method");
  eval_cmd->add_option("--trial-s", eval.trial_s, "seconds of rotating in place per trial");
  eval_cmd->add_option("--particles", eval.particles, "particles of every filter");
  eval_cmd->add_option("-j,--jobs", eval.jobs, "trials run at once (0: all cores); the tables do not depend on it");
  eval_cmd->add_option("--initial-particles", eval.initial_particles,
                       "every filter takes its first scan with this many, then keeps --particles (default: no more)");
  eval_cmd->add_option("--radius", eval.seed_radius_m, "Relo-Net seeding radius, m");
  eval_cmd->add_option("--half-angle", eval.seed_half_angle_rad, "Relo-Net seeding half angle, rad");
  eval_cmd->add_option("--min-mode-weight", eval.min_mode_weight,
                       "K-mode models: seed around every mode at least this heavy");
  eval_cmd->add_option("--queries", eval.queries,
                       "ask the CNN at this many scans 1 s apart and seed around all their modes");
  eval_cmd->add_option("--seed", eval.seed, "seed of the trials")->check(SeedValidator());
  eval_cmd->add_option("-o,--output", eval.output, "also write the tables (markdown) to this file");
  eval_cmd->add_flag("-v,--verbose", eval.verbose, "print each failed trial's true and final pose");

  semloc::harness::RelocReplayArgs replay;
  CLI::App* replay_cmd = reloc_cmd->add_subcommand("replay", "relocation on a recorded dataset's (real) scans, kidnapped at evenly spaced scans");
  replay_cmd->add_option("dataset", replay.dataset, "dataset directory (e.g. from semloc import carmen)")->required();
  replay_cmd->add_option("scenarios", replay.scenarios, "scenario YAML files (the model's scenes)")->required();
  replay_cmd->add_option("--scene", replay.scene, "name of the scenario the dataset was recorded in")->required();
  replay_cmd->add_option("--model", replay.model, "model file from semloc reloc train")->required();
  AddSet(replay_cmd, &replay.overrides, "override a scenario key (every scenario)");
  replay_cmd->add_option("--kidnaps", replay.kidnaps, "evenly spaced kidnaps");
  replay_cmd->add_option("--scans", replay.scans, "scans per trial");
  replay_cmd->add_option("--particles", replay.particles, "particles of every filter");
  replay_cmd->add_option("--initial-particles", replay.initial_particles,
                         "every filter takes its first scan with this many, then keeps --particles (default: no more)");
  replay_cmd->add_option("--radius", replay.seed_radius_m, "Relo-Net seeding radius, m");
  replay_cmd->add_option("--half-angle", replay.seed_half_angle_rad, "Relo-Net seeding half angle, rad");
  replay_cmd->add_option("--min-mode-weight", replay.min_mode_weight,
                         "K-mode models: seed around every mode at least this heavy");
  replay_cmd->add_option("--queries", replay.queries,
                         "ask the CNN at this many scans 1 s apart and seed around all their modes");
  replay_cmd->add_option("--seed", replay.seed, "seed of the filters")->check(SeedValidator());
  replay_cmd->add_option("-o,--output", replay.output, "also write the table (markdown) to this file");

  semloc::harness::RelocChannelsArgs channels;
  CLI::App* channels_cmd = reloc_cmd->add_subcommand("channels", "Table IV/V analog: CNN error against input channels");
  channels_cmd->add_option("scenarios", channels.scenarios, "scenario YAML files")->required();
  AddSet(channels_cmd, &channels.overrides, "override a scenario key (every scenario)");
  channels_cmd->add_option("--samples", channels.samples_per_scene, "training samples per scene");
  channels_cmd->add_option("--test-samples", channels.test_samples_per_scene, "test samples per scene");
  channels_cmd->add_option("--epochs", channels.epochs, "epochs per model");
  channels_cmd->add_flag("--canonical", channels.canonical, "canonical-frame inputs (see reloc train)");
  channels_cmd->add_option("--threads", channels.threads, "libtorch threads");
  channels_cmd->add_option("--seed", channels.seed, "seed")->check(SeedValidator());
  channels_cmd->add_option("-o,--output", channels.output, "also write the table (markdown) to this file");

  semloc::harness::EvalArgs evaluate;
  CLI::App* evaluate_cmd = app.add_subcommand("eval", "score any trajectory (TUM) against a dataset's ground truth with semloc's metrics");
  evaluate_cmd->add_option("dataset", evaluate.dataset, "dataset directory (its groundtruth.tum, events.csv, meta.json, map.json)")->required();
  evaluate_cmd->add_option("estimate", evaluate.estimate, "the trajectory: TUM lines 't x y z qx qy qz qw'")->required();
  evaluate_cmd->add_option("-o,--output", evaluate.output, "write metrics.json, errors.csv, the trajectories and plots here");
  evaluate_cmd->add_option("--covariance", evaluate.covariance,
                           "the estimate's covariance, mode mass and localized flags (default: estimate_covariance.csv beside it, if there)");
  evaluate_cmd->add_option("--max-dt", evaluate.max_dt_s, "pair each pose with the ground truth within this many seconds");
  evaluate_cmd->add_flag("-q,--quiet", evaluate.quiet, "no summary");

  CLI::App* map_cmd = app.add_subcommand("map", "ROS map_server maps: export a scenario's, build one from a dataset");
  map_cmd->require_subcommand(1);
  semloc::harness::MapExportArgs map_export;
  CLI::App* export_cmd = map_cmd->add_subcommand("export", "write a scenario's world as a map_server map (PGM + YAML)");
  export_cmd->add_option("scenario", map_export.scenario, "scenario YAML file")->required();
  export_cmd->add_option("-o,--output", map_export.output, "FILE.yaml to write (FILE.pgm beside it)")->required();
  AddSet(export_cmd, &map_export.overrides, "override a scenario key");
  export_cmd->add_option("--resolution", map_export.resolution_m, "m per cell for floor-plan worlds");
  export_cmd->add_flag("-q,--quiet", map_export.quiet, "print nothing on success");
  semloc::harness::MapBuildArgs map_build;
  CLI::App* build_cmd = map_cmd->add_subcommand("build", "occupancy-grid mapping with known poses from a dataset's laser");
  build_cmd->add_option("dataset", map_build.dataset, "dataset directory (semloc sim or semloc import carmen)")->required();
  build_cmd->add_option("-o,--output", map_build.output, "FILE.yaml to write (FILE.pgm beside it)")->required();
  build_cmd->add_option("--resolution", map_build.resolution_m, "m per cell");
  build_cmd->add_option("--max-range", map_build.max_range_m, "use returns up to this range, m");
  build_cmd->add_flag("-q,--quiet", map_build.quiet, "print nothing on success");

  CLI::App* import_cmd = app.add_subcommand("import", "convert a real recording to semloc's dataset format");
  import_cmd->require_subcommand(1);
  semloc::harness::ImportCarmenArgs carmen;
  CLI::App* carmen_cmd = import_cmd->add_subcommand("carmen", "a CARMEN log (FLASER, ODOM, PARAM; plain or .gz)");
  carmen_cmd->add_option("log", carmen.log, "LOG or LOG.gz")->required();
  carmen_cmd->add_option("-o,--output", carmen.output, "dataset directory to write")->required();
  carmen_cmd->add_option("--angle-min", carmen.angle_min_deg, "first beam's angle, deg (default: decided from the log)");
  carmen_cmd->add_option("--angle-increment", carmen.angle_increment_deg,
                         "between beams, deg (default: ROBOTLASER1, PARAM laser_front_laser_fov/_resolution, else "
                         "180 deg over the n beams)");
  carmen_cmd->add_flag("--estimate-geometry", carmen.estimate_geometry,
                       "use the increment and first beam whose map is sharpest; print each candidate's score");
  carmen_cmd->add_option("--rate", carmen.rate_hz,
                         "scans per second, for timestamps synthesised when the log's do not increase")
      ->capture_default_str();
  carmen_cmd->add_option("--range-max", carmen.range_max_m,
                         "no-return at or beyond this, m (default: PARAM robot_front_laser_max, else 80)");
  carmen_cmd->add_option("--seed", carmen.seed, "seed of simulated odometry")->check(SeedValidator());
  AddFormat(carmen_cmd, &carmen.format);
  carmen_cmd->add_flag("-q,--quiet", carmen.quiet, "print nothing on success");

  semloc::harness::ImportRosbagArgs rosbag_in;
  CLI::App* rosbag_in_cmd = import_cmd->add_subcommand("rosbag", "a ROS 1 bag (LaserScan, Odometry, Imu, tf)");
  rosbag_in_cmd->add_option("bag", rosbag_in.bag, "BAG")->required();
  rosbag_in_cmd->add_option("-o,--output", rosbag_in.output, "dataset directory to write")->required();
  auto topic_options = [](CLI::App* cmd, semloc::RosbagTopics* t) {
    cmd->add_option("--scan", t->scan, "sensor_msgs/LaserScan topic")->capture_default_str();
    cmd->add_option("--odom", t->odom, "nav_msgs/Odometry topic")->capture_default_str();
    cmd->add_option("--imu", t->imu, "sensor_msgs/Imu topic (optional)")->capture_default_str();
    cmd->add_option("--truth", t->truth, "nav_msgs/Odometry ground truth in the map frame (optional)")
        ->capture_default_str();
    cmd->add_option("--tf", t->tf, "tf2_msgs/TFMessage topic")->capture_default_str();
    cmd->add_option("--tf-static", t->tf_static, "tf2_msgs/TFMessage static topic")->capture_default_str();
  };
  topic_options(rosbag_in_cmd, &rosbag_in.topics);
  rosbag_in_cmd->add_flag("--strict", rosbag_in.strict, "a damaged sample is an error (default: skipped and counted)");
  AddFormat(rosbag_in_cmd, &rosbag_in.format);
  rosbag_in_cmd->add_flag("-q,--quiet", rosbag_in.quiet, "print nothing on success");
  CLI::App* export_data_cmd = app.add_subcommand("export", "write a dataset in another format");
  export_data_cmd->require_subcommand(1);
  semloc::harness::ExportRosbagArgs rosbag_out;
  CLI::App* rosbag_out_cmd = export_data_cmd->add_subcommand("rosbag", "as a ROS 1 bag (for nav2 AMCL, Beluga)");
  rosbag_out_cmd->add_option("dataset", rosbag_out.dataset, "dataset directory")->required();
  rosbag_out_cmd->add_option("-o,--output", rosbag_out.output, "BAG to write")->required();
  topic_options(rosbag_out_cmd, &rosbag_out.topics);
  rosbag_out_cmd->add_flag("-q,--quiet", rosbag_out.quiet, "print nothing on success");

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

  semloc::harness::VideoArgs video;
  CLI::App* video_cmd = app.add_subcommand("video", "render a run's particles.bin (semloc run --dump-particles) as MP4");
  video_cmd->add_option("run_dir", video.run_dir, "the run's output directory")->required();
  video_cmd->add_option("-o,--output", video.output, "the MP4 (default RUN_DIR/video.mp4)");
  video_cmd->add_option("--fps", video.options.fps, "video frames per second")->capture_default_str();
  video_cmd->add_option("--duration", video.options.duration_s, "the video's length in s (0: real time)")
      ->capture_default_str();
  video_cmd->add_option("--still", video.options.still_s, "write one frame, at this run time (s), as PNG to -o instead");
  video_cmd->add_flag("-q,--quiet", video.quiet, "print nothing on success");

  semloc::harness::ReportArgs report;
  CLI::App* report_cmd = app.add_subcommand("report", "one self-contained HTML page of a run, a sweep or a command's table");
  report_cmd->add_option("input", report.input, "a run directory, a sweep directory, or a table written with -o")->required();
  report_cmd->add_option("-o,--output", report.output, "the HTML file")->required();
  report_cmd->add_flag("-q,--quiet", report.quiet, "print nothing on success");

  std::string bench_json, bench_out;
  CLI::App* bench_cmd = app.add_subcommand("bench-plot", "plot micro-benchmark JSON: cost against particles, observations, map size");
  bench_cmd->add_option("json", bench_json, "semloc_micro_benchmarks --benchmark_out=FILE --benchmark_out_format=json")->required();
  bench_cmd->add_option("-o,--output", bench_out, "directory for the PNGs")->required();

  // A list's default is empty: print none rather than "=[]".
  std::function<void(CLI::App*)> clear_list_defaults = [&](CLI::App* command) {
    for (CLI::Option* option : command->get_options())
      if (option->get_default_str() == "[]") option->default_str("");
    for (CLI::App* sub : command->get_subcommands({})) clear_list_defaults(sub);
  };
  clear_list_defaults(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // semloc's one error form, with where to look for the usage.
    std::fprintf(stderr, "error: <command line>: %s\nRun 'semloc --help' or 'semloc COMMAND --help' for the usage.\n",
                 e.what());
    return 2;
  }
  try {
    // An output that is, holds or lies inside one of the command's inputs is refused
    // before anything is read (semloc run D.yaml --dataset D -o D would replace D).
    using semloc::RefuseOutputOverInputs;
    auto with = [](std::vector<std::string> list, const std::string& one) {
      list.push_back(one);
      return list;
    };
    if (sim_cmd->parsed()) RefuseOutputOverInputs(sim.output_dir, {sim.scenario});
    if (run_cmd->parsed()) RefuseOutputOverInputs(run.output_dir, {run.scenario, run.dataset});
    if (ablate_cmd->parsed()) RefuseOutputOverInputs(ablate.output, {ablate.scenario});
    if (train_cmd->parsed()) RefuseOutputOverInputs(train.output, train.scenarios);
    if (eval_cmd->parsed()) RefuseOutputOverInputs(eval.output, with(eval.scenarios, eval.model));
    if (channels_cmd->parsed()) RefuseOutputOverInputs(channels.output, channels.scenarios);
    if (replay_cmd->parsed()) RefuseOutputOverInputs(replay.output, with(with(replay.scenarios, replay.dataset), replay.model));
    // A report may go beside the run's files (RUN/report.html), not over them.
    if (report_cmd->parsed()) RefuseOutputOverInputs(report.output, {report.input}, /*may_lie_inside=*/true);
    // A video goes into its run's directory by default: only the files it reads are inputs.
    if (video_cmd->parsed()) RefuseOutputOverInputs(video.output, {video.run_dir + "/particles.bin", video.run_dir + "/metrics.json"});
    if (bench_cmd->parsed()) RefuseOutputOverInputs(bench_out, {bench_json});
    if (merge_cmd->parsed()) RefuseOutputOverInputs(merge.output, {});
    if (sweep_cmd->parsed()) RefuseOutputOverInputs(sweep.output, {sweep.sweep});
    if (export_cmd->parsed()) RefuseOutputOverInputs(map_export.output, {map_export.scenario});
    if (build_cmd->parsed()) RefuseOutputOverInputs(map_build.output, {map_build.dataset});
    if (carmen_cmd->parsed()) RefuseOutputOverInputs(carmen.output, {carmen.log});
    if (rosbag_in_cmd->parsed()) RefuseOutputOverInputs(rosbag_in.output, {rosbag_in.bag});
    if (rosbag_out_cmd->parsed()) RefuseOutputOverInputs(rosbag_out.output, {rosbag_out.dataset});
    if (evaluate_cmd->parsed()) {
      RefuseOutputOverInputs(evaluate.output, {evaluate.dataset, evaluate.estimate, evaluate.covariance});
      return semloc::harness::RunEvalCommand(evaluate);
    }
    if (sim_cmd->parsed()) return semloc::harness::RunSimCommand(sim);
    if (run_cmd->parsed()) return semloc::harness::RunPipelineCommand(run);
    if (ablate_cmd->parsed()) return semloc::harness::RunAblateCommand(ablate);
    if (train_cmd->parsed()) return semloc::harness::RunRelocTrain(train);
    if (eval_cmd->parsed()) return semloc::harness::RunRelocEval(eval);
    if (channels_cmd->parsed()) return semloc::harness::RunRelocChannels(channels);
    if (replay_cmd->parsed()) return semloc::harness::RunRelocReplay(replay);
    if (report_cmd->parsed()) return semloc::harness::RunReportCommand(report);
    if (video_cmd->parsed()) return semloc::harness::RunVideoCommand(video);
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
    if (rosbag_in_cmd->parsed()) return semloc::harness::RunImportRosbag(rosbag_in);
    if (rosbag_out_cmd->parsed()) return semloc::harness::RunExportRosbag(rosbag_out);
  } catch (const semloc::InterruptedError&) {
    std::fprintf(stderr, "interrupted\n");
    return 130;
  } catch (const semloc::InputError& e) {
    if (semloc::Interrupted()) {  // a sweep's cell cut short reports itself as its error
      std::fprintf(stderr, "interrupted\n");
      return 130;
    }
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
