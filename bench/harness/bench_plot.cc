#include "bench/harness/bench_plot.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "bench/harness/plot.h"
#include "core/error.h"
#include "core/output_files.h"

namespace semloc::harness {
namespace {

double ToMs(double t, const std::string& unit) {
  if (unit == "ns") return t * 1e-6;
  if (unit == "us") return t * 1e-3;
  if (unit == "s") return t * 1e3;
  return t;
}

}  // namespace

std::map<std::string, BenchRow> ReadBenchJson(const std::string& path, int* skipped) {
  *skipped = 0;
  std::ifstream f(path);
  if (!f) throw InputError(path, 0, "cannot read the benchmark JSON");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not Google Benchmark JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("benchmarks")) {
    throw InputError(path, 0, "no 'benchmarks' array (use --benchmark_out_format=json)");
  }
  // Median of the repetitions when there are aggregates, else the single run.
  std::map<std::string, BenchRow> rows;
  if (!j.at("benchmarks").is_array()) throw InputError(path, 0, "'benchmarks': expected an array");
  try {
    for (const auto& b : j.at("benchmarks")) {
      if (!b.is_object()) throw InputError(path, 0, "'benchmarks': expected an array of objects");
      const std::string run_type = b.value("run_type", "iteration");
      if (run_type == "aggregate" && b.value("aggregate_name", "") != "median") continue;
      std::string name = b.value("run_name", b.value("name", ""));
      BenchRow r;
      size_t slash = name.find('/');
      r.family = name.substr(0, slash);
      bool finite = true;
      while (slash != std::string::npos) {
        const size_t next = name.find('/', slash + 1);
        const std::string part = name.substr(slash + 1, next == std::string::npos ? std::string::npos : next - slash - 1);
        const size_t colon = part.find(':');
        if (colon != std::string::npos) {
          const double v = std::atof(part.c_str() + colon + 1);
          finite = finite && std::isfinite(v);
          r.args[part.substr(0, colon)] = v;
        }
        slash = next;
      }
      r.ms = ToMs(b.value("real_time", 0.0), b.value("time_unit", "ns"));
      if (!finite || !std::isfinite(r.ms) || r.ms < 0) {
        ++*skipped;
        continue;
      }
      if (run_type == "aggregate" || !rows.count(name)) rows[name] = r;
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not Google Benchmark JSON: ") + e.what());
  }
  return rows;
}

std::vector<std::pair<std::string, cv::Mat>> DrawBenchPlots(const std::map<std::string, BenchRow>& rows) {
  // One plot per (family, swept argument): the rows where every other argument is at its
  // base value.
  struct Spec {
    const char* family;
    const char* x;
    std::map<std::string, double> base;
    const char* file;
    const char* title;
  };
  const Spec specs[] = {
      {"BM_MclUpdate", "particles", {{"obs", 10}, {"objects", 100}, {"threads", 1}}, "mcl_update_vs_particles.png",
       "semantic MCL update, 10 observations, 100 objects"},
      {"BM_MclUpdate", "obs", {{"particles", 10000}, {"objects", 100}, {"threads", 1}}, "mcl_update_vs_observations.png",
       "semantic MCL update, 10 000 particles, 100 objects"},
      {"BM_MclUpdate", "objects", {{"particles", 10000}, {"obs", 10}, {"threads", 1}}, "mcl_update_vs_map_size.png",
       "semantic MCL update, 10 000 particles, 10 observations"},
      {"BM_LaserMclUpdate", "particles", {{"beams", 60}, {"threads", 1}}, "laser_update_vs_particles.png",
       "laser MCL update, 60 beams"},
  };
  std::vector<std::pair<std::string, cv::Mat>> plots;
  for (const Spec& s : specs) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& [name, r] : rows) {
      if (r.family != s.family || !r.args.count(s.x)) continue;
      bool base = true;
      for (const auto& [k, v] : s.base)
        if (!r.args.count(k) || r.args.at(k) != v) base = false;
      if (base) pts.emplace_back(r.args.at(s.x), r.ms);
    }
    if (pts.size() < 2) continue;
    std::sort(pts.begin(), pts.end());
    Series line{"time per update (ms)", {}, {}, PaletteColour(1), {}, {}};
    for (const auto& [x, y] : pts) line.x.push_back(x), line.y.push_back(y);
    // Both axes logarithmic where the sweep spans decades (particles 100 .. 100 000).
    plots.emplace_back(s.file, DrawLinePlot({line}, s.title, {s.x, "time per update (ms)", true, true, true}));
  }
  return plots;
}

int RunBenchPlot(const std::string& path, const std::string& out) {
  int skipped = 0;
  const std::map<std::string, BenchRow> rows = ReadBenchJson(path, &skipped);
  if (skipped > 0) {
    std::fprintf(stderr, "warning: %s: %d benchmark row(s) with a time or argument that is not a finite number >= 0 skipped\n",
                 path.c_str(), skipped);
  }
  const auto plots = DrawBenchPlots(rows);
  StagedDirectory dir(out);  // the plots appear together, replacing only an output of semloc's
  for (const auto& [file, image] : plots) WriteImagePng((std::filesystem::path(dir.path()) / file).string(), image);
  dir.Commit();
  std::printf("semloc bench-plot: %zu plot(s) from %zu benchmark rows into %s\n", plots.size(), rows.size(), out.c_str());
  return 0;
}

}  // namespace semloc::harness
