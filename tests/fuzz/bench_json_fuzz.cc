// Google Benchmark JSON for `semloc bench-plot`: read, then every plot drawn (in memory).
#include "bench/harness/bench_plot.h"
#include "core/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = semloc::fuzz::ScratchDir() / "bench.json";
  semloc::fuzz::WriteFile(file, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    int skipped = 0;
    semloc::harness::DrawBenchPlots(semloc::harness::ReadBenchJson(file.string(), &skipped));
  } catch (const semloc::InputError&) {
  }
  return 0;
}
