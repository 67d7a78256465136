// The semloc command: simulate scenarios, run the localization pipeline on them,
// ablate and benchmark. Only this file decides exit codes.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <cstdio>
#include <exception>

#include "bench/harness/commands.h"
#include "localization/core/error.h"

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (sim_cmd->parsed()) return semloc::harness::RunSimCommand(sim);
    if (run_cmd->parsed()) return semloc::harness::RunPipelineCommand(run);
    if (ablate_cmd->parsed()) return semloc::harness::RunAblateCommand(ablate);
  } catch (const semloc::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
