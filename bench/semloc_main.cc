// The semloc command: simulate scenarios, run the localization pipeline on them,
// ablate and benchmark. Only this file decides exit codes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "bench/harness/commands.h"
#include "localization/core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"semloc: simulation-and-benchmark harness for indoor localization"};
  app.require_subcommand(1);

  semloc::harness::SimArgs sim;
  CLI::App* sim_cmd = app.add_subcommand("sim", "simulate a scenario and write a recorded dataset");
  sim_cmd->add_option("scenario", sim.scenario, "scenario YAML file")->required();
  sim_cmd->add_option("-o,--output", sim.output_dir, "output dataset directory")->required();
  sim_cmd->add_option("--set", sim.overrides, "override a scenario key: section.key=value");
  sim_cmd->add_flag("-q,--quiet", sim.quiet, "print nothing on success");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (sim_cmd->parsed()) return semloc::harness::RunSimCommand(sim);
  } catch (const semloc::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
