// `semloc bench-plot BENCH.json -o DIR`: PNG plots of the micro-benchmarks' cost against
// particles, observations and map size, from Google Benchmark's JSON output
// (`semloc_micro_benchmarks --benchmark_out=BENCH.json --benchmark_out_format=json`).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace semloc::harness {

// One benchmark row: "BM_MclUpdate/particles:100/obs:10" -> family BM_MclUpdate and
// args {particles: 100, obs: 10}; ms is the median's (else the single run's) real time.
struct BenchRow {
  std::string family;
  std::map<std::string, double> args;
  double ms = 0;
};

// The rows of a Google Benchmark JSON file by name. Throws InputError (naming the file)
// on anything that is not such a file; a row whose time or an argument is not a finite
// number >= 0 is skipped and counted in *skipped.
std::map<std::string, BenchRow> ReadBenchJson(const std::string& path, int* skipped);

// The plots bench-plot draws from those rows: (file name, image), each needing at least
// two points.
std::vector<std::pair<std::string, cv::Mat>> DrawBenchPlots(const std::map<std::string, BenchRow>& rows);

int RunBenchPlot(const std::string& json_path, const std::string& output_dir);

}  // namespace semloc::harness
