// `semloc bench-plot BENCH.json -o DIR`: PNG plots of the micro-benchmarks' cost against
// particles, observations and map size, from Google Benchmark's JSON output
// (`semloc_micro_benchmarks --benchmark_out=BENCH.json --benchmark_out_format=json`).
#pragma once

#include <string>

namespace semloc::harness {

int RunBenchPlot(const std::string& json_path, const std::string& output_dir);

}  // namespace semloc::harness
