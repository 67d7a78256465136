// The scenario loader on arbitrary YAML text, with one --set override taken from the
// input's second part (NUL-separated).
#include "core/error.h"
#include "fuzz_util.h"
#include "sim/world/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = semloc::fuzz::Split(data, size, 2);
  std::vector<std::string> overrides;
  if (!parts[1].empty()) overrides.emplace_back(parts[1]);
  try {
    semloc::sim::ParseScenario(std::string(parts[0]), (semloc::fuzz::ScratchDir() / "fuzz.yaml").string(), overrides);
  } catch (const semloc::InputError&) {
  }
  return 0;
}
