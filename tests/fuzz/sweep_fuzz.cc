// The sweep file (`semloc sweep SWEEP.yaml --list`): the input is written as
// SCRATCH/sweeps/fuzz.yaml, beside links SCRATCH/NAME.yaml to the shipped scenarios, so
// that the shipped sweeps' `../classroom.yaml` resolve and each cell's scenario is loaded.
#include <filesystem>

#include "bench/harness/sweep.h"
#include "core/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path file = [] {
    const fs::path dir = semloc::fuzz::ScratchDir();
    fs::create_directories(dir / "sweeps");
    for (const auto& e : fs::directory_iterator(fs::path(SEMLOC_SOURCE_DIR) / "scenarios"))
      if (e.path().extension() == ".yaml") fs::create_symlink(e.path(), dir / e.path().filename());
    return dir / "sweeps" / "fuzz.yaml";
  }();
  semloc::fuzz::WriteFile(file, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    semloc::harness::CheckSweep(file.string());
  } catch (const semloc::InputError&) {
  }
  return 0;
}
