// The `semloc` subcommands as library functions, so tests can call them. Each returns
// the process exit code: 0 ok, 2 bad input (nothing written), 1 internal error.
#pragma once

#include <string>
#include <vector>

namespace semloc::harness {

struct SimArgs {
  std::string scenario;
  std::string output_dir;
  std::vector<std::string> overrides;  // --set key=value
  bool quiet = false;
};

int RunSimCommand(const SimArgs& args);

}  // namespace semloc::harness
