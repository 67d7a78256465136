#include "bench/harness/sweep.h"

#include "bench/harness/metrics.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

#include "bench/harness/commands.h"
#include "bench/harness/plot.h"
#include "bench/harness/progress.h"
#include "bench/harness/provenance.h"
#include "bench/harness/statistics.h"
#include "core/interrupt.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "core/error.h"
#include "core/json_int.h"
#include "sim/world/scenario.h"
#include "sim/world/yaml_section.h"

namespace semloc::harness {
namespace {

namespace fs = std::filesystem;

// The figures a cell contributes: the metrics table's (bench/harness/metrics.h), all
// deterministic for a seed (timings stay in the cell's metrics.json), so a merged sweep
// equals a single run byte for byte.
const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> names;
    for (const Metric& m : Metrics()) names.push_back(m.name);
    return names;
  }();
  return k;
}

size_t MetricIndex(const std::string& name) {
  return static_cast<size_t>(std::find(MetricNames().begin(), MetricNames().end(), name) - MetricNames().begin());
}

struct Plot {
  std::string x, metric, series;  // series: an option key, or "" for one line per scenario
};

// A heat map over two swept keys of the ratio of a metric between two values of a third,
// paired by seed (docs/scale-out.md, "Heat maps").
struct HeatMapPlot {
  std::string x, y, metric, ratio, numerator, denominator;
};

// Beyond this many cells (or seeds, configurations, scenarios) a sweep file is an error:
// at seconds per cell it would run for days, and expanding it would take unbounded memory.
constexpr size_t kMaxSweepCells = 10000;

struct Cell {
  int index = 0;
  int config = 0;
  std::string scenario_file, scenario_name;
  uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> options;  // key -> YAML value text
};

struct Sweep {
  std::string name;
  std::vector<std::string> option_keys;  // columns, in order
  std::vector<Cell> cells;
  std::vector<Plot> plots;
  std::vector<HeatMapPlot> heatmaps;
};

std::string Flow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string CellName(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", index);
  return buf;
}

std::vector<std::string> Overrides(const Cell& c) {
  std::vector<std::string> o;
  for (const auto& [k, v] : c.options) o.push_back(k + "=" + v);
  if (c.seed != 0) o.push_back("seed=" + std::to_string(c.seed));
  return o;
}

Sweep LoadSweep(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "cannot read the sweep file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, e.msg);
  }
  sim::CheckNoDuplicateKeys(root, path);  // and no alias bomb: bounded before it is walked
  if (!root.IsMap()) throw InputError(path, 1, "expected a YAML map (name, scenarios, seeds, grid or configurations)");
  sim::CheckNoDuplicateKeys(root, path);
  sim::YamlSection top(root, "", path);
  Sweep sw;
  sw.name = top.RequireString("name");
  std::vector<std::string> scenarios;
  const YAML::Node sn = top.Take("scenarios");
  if (!sn.IsSequence() || sn.size() == 0) top.Fail("scenarios", "expected a list of scenario files");
  for (const YAML::Node& s : sn) {
    if (!s.IsScalar()) top.FailAt(s, "scenarios", "expected a file name");
    scenarios.push_back((fs::path(path).parent_path() / s.Scalar()).lexically_normal().string());
  }
  std::vector<uint64_t> seeds;
  const YAML::Node seeds_node = top.Take("seeds");
  if (!seeds_node || seeds_node.IsNull()) {
    seeds = {0};  // 0: the scenario's own seed
  } else if (seeds_node.IsScalar()) {
    int n = 0;
    try {
      n = seeds_node.as<int>();
    } catch (const YAML::Exception&) {
    }
    if (n < 1 || static_cast<size_t>(n) > kMaxSweepCells) {
      top.FailAt(seeds_node, "seeds", "expected a count from 1 to " + std::to_string(kMaxSweepCells) + " or a list of seeds");
    }
    for (int k = 1; k <= n; ++k) seeds.push_back(k);
  } else if (seeds_node.IsSequence()) {
    for (const YAML::Node& s : seeds_node) {
      try {
        seeds.push_back(s.as<uint64_t>());
      } catch (const YAML::Exception&) {
        top.FailAt(s, "seeds", "expected a non-negative integer");
      }
    }
  } else {
    top.FailAt(seeds_node, "seeds", "expected a count or a list");
  }
  // Fixed overrides of every cell.
  std::vector<std::pair<std::string, std::string>> fixed;
  const YAML::Node set = top.Take("set");
  if (set && !set.IsNull()) {
    if (!set.IsMap()) top.FailAt(set, "set", "expected a map of key.path: value");
    for (const auto& kv : set) fixed.emplace_back(kv.first.Scalar(), Flow(kv.second));
  }
  // Configurations: the cartesian product of grid:, or the list configurations:.
  std::vector<std::vector<std::pair<std::string, std::string>>> configs;
  const YAML::Node grid = top.Take("grid"), list = top.Take("configurations");
  if (grid && list) top.Fail("grid", "give grid or configurations, not both");
  if (grid) {
    if (!grid.IsMap() || grid.size() == 0) top.FailAt(grid, "grid", "expected a map of key.path: [values]");
    configs = {{}};
    for (const auto& kv : grid) {
      const std::string key = kv.first.Scalar();
      if (!kv.second.IsSequence() || kv.second.size() == 0) top.FailAt(kv.second, "grid." + key, "expected a list of values");
      if (configs.size() * kv.second.size() > kMaxSweepCells) {
        top.FailAt(kv.second, "grid." + key, "the grid has more than " + std::to_string(kMaxSweepCells) +
                                                 " configurations; split the sweep");
      }
      sw.option_keys.push_back(key);
      std::vector<std::vector<std::pair<std::string, std::string>>> next;
      for (const auto& c : configs)
        for (const YAML::Node& v : kv.second) {
          auto d = c;
          d.emplace_back(key, Flow(v));
          next.push_back(std::move(d));
        }
      configs = std::move(next);
    }
  } else if (list) {
    if (!list.IsSequence() || list.size() == 0) top.FailAt(list, "configurations", "expected a list of maps");
    for (const YAML::Node& c : list) {
      if (!c.IsMap()) top.FailAt(c, "configurations", "expected a map of key.path: value");
      std::vector<std::pair<std::string, std::string>> conf;
      for (const auto& kv : c) {
        const std::string key = kv.first.Scalar();
        conf.emplace_back(key, Flow(kv.second));
        if (std::find(sw.option_keys.begin(), sw.option_keys.end(), key) == sw.option_keys.end())
          sw.option_keys.push_back(key);
      }
      configs.push_back(std::move(conf));
    }
  } else {
    configs = {{}};
  }
  for (sim::YamlSection& p : top.Sequence("plots")) {
    Plot pl;
    pl.x = p.RequireString("x");
    pl.metric = p.RequireString("metric");
    p.Get("series", &pl.series);
    if (std::find(sw.option_keys.begin(), sw.option_keys.end(), pl.x) == sw.option_keys.end())
      p.Fail("x", "expected one of the swept keys");
    if (!pl.series.empty() && std::find(sw.option_keys.begin(), sw.option_keys.end(), pl.series) == sw.option_keys.end())
      p.Fail("series", "expected one of the swept keys");
    if (std::find(MetricNames().begin(), MetricNames().end(), pl.metric) == MetricNames().end())
      p.Fail("metric", "expected one of the results.csv metrics (docs/scale-out.md)");
    p.Finish();
    sw.plots.push_back(pl);
  }
  std::vector<sim::YamlSection> heatmap_sections = top.Sequence("heatmaps");
  for (sim::YamlSection& h : heatmap_sections) {
    HeatMapPlot hm;
    hm.x = h.RequireString("x");
    hm.y = h.RequireString("y");
    hm.metric = h.RequireString("metric");
    hm.ratio = h.RequireString("ratio");
    hm.numerator = h.RequireString("numerator");
    hm.denominator = h.RequireString("denominator");
    for (const auto& [key, value] : {std::pair{"x", hm.x}, {"y", hm.y}, {"ratio", hm.ratio}}) {
      if (std::find(sw.option_keys.begin(), sw.option_keys.end(), value) == sw.option_keys.end())
        h.Fail(key, "expected one of the swept keys");
    }
    if (hm.x == hm.y || hm.x == hm.ratio || hm.y == hm.ratio) h.Fail("ratio", "expected three different keys");
    const auto metric = std::find(MetricNames().begin(), MetricNames().end(), hm.metric);
    if (metric == MetricNames().end() || Metrics()[static_cast<size_t>(metric - MetricNames().begin())].rate)
      h.Fail("metric", "expected one of the results.csv metrics that is not a rate (docs/scale-out.md)");
    h.Finish();
    sw.heatmaps.push_back(hm);
  }
  top.Finish();
  const size_t cells = configs.size() * scenarios.size() * seeds.size();
  if (seeds.size() > kMaxSweepCells || scenarios.size() > kMaxSweepCells || configs.size() > kMaxSweepCells ||
      cells > kMaxSweepCells) {
    throw InputError(path, 1, "the sweep has " + std::to_string(cells) + " cells, more than " +
                                  std::to_string(kMaxSweepCells) + "; split it into several sweeps");
  }
  // Cells, config-major; every (configuration, scenario) is loaded once here -- the seed
  // changes no key -- so a bad key fails before anything runs.
  for (size_t c = 0; c < configs.size(); ++c) {
    for (const std::string& file : scenarios) {
      std::string scenario_name;
      for (uint64_t seed : seeds) {
        Cell cell;
        cell.index = static_cast<int>(sw.cells.size());
        cell.config = static_cast<int>(c);
        cell.scenario_file = file;
        cell.seed = seed;
        cell.options = fixed;
        cell.options.insert(cell.options.end(), configs[c].begin(), configs[c].end());
        if (scenario_name.empty()) scenario_name = sim::LoadScenario(file, Overrides(cell)).name;
        cell.scenario_name = scenario_name;
        sw.cells.push_back(std::move(cell));
      }
    }
  }
  // A heat map's cells must be one configuration each: every other key holds one value,
  // and the ratio's two values are in the grid.
  for (size_t i = 0; i < sw.heatmaps.size(); ++i) {
    const HeatMapPlot& hm = sw.heatmaps[i];
    sim::YamlSection& h = heatmap_sections[i];
    std::map<std::string, std::set<std::string>> values;
    for (const Cell& c : sw.cells)
      for (const auto& [k, v] : c.options) values[k].insert(v);
    for (const auto& [k, v] : values) {
      if (v.size() > 1 && k != hm.x && k != hm.y && k != hm.ratio)
        h.Fail("ratio", "the grid also sweeps " + k + "; a heat map needs every key but x, y and ratio fixed");
    }
    for (const auto& [key, value] : {std::pair{"numerator", hm.numerator}, {"denominator", hm.denominator}}) {
      if (!values[hm.ratio].count(value)) h.Fail(key, "expected one of the values " + hm.ratio + " takes in the grid");
    }
  }
  return sw;
}

nlohmann::json SweepJson(const Sweep& sw) {
  nlohmann::json j;
  j["format"] = "semloc-sweep";
  j["version"] = 1;
  j["name"] = sw.name;
  j["option_keys"] = sw.option_keys;
  nlohmann::json cells = nlohmann::json::array();
  for (const Cell& c : sw.cells) {
    nlohmann::json o = nlohmann::json::array();
    for (const auto& [k, v] : c.options) o.push_back({k, v});
    cells.push_back({{"index", c.index}, {"config", c.config}, {"scenario", c.scenario_file},
                     {"scenario_name", c.scenario_name}, {"seed", c.seed}, {"options", o}});
  }
  j["cells"] = cells;
  nlohmann::json plots = nlohmann::json::array();
  for (const Plot& p : sw.plots) plots.push_back({{"x", p.x}, {"metric", p.metric}, {"series", p.series}});
  j["plots"] = plots;
  if (!sw.heatmaps.empty()) {  // only then: sweep.json of a sweep without one stays as it was
    nlohmann::json maps = nlohmann::json::array();
    for (const HeatMapPlot& h : sw.heatmaps) {
      maps.push_back({{"x", h.x}, {"y", h.y}, {"metric", h.metric}, {"ratio", h.ratio}, {"numerator", h.numerator},
                      {"denominator", h.denominator}});
    }
    j["heatmaps"] = maps;
  }
  return j;
}

Sweep SweepFromJson(const nlohmann::json& j) {
  Sweep sw;
  sw.name = j.at("name");
  sw.option_keys = j.at("option_keys").get<std::vector<std::string>>();
  for (const auto& c : j.at("cells")) {
    Cell cell;
    cell.index = JsonInt<int>(c, "index");
    cell.config = JsonInt<int>(c, "config");
    cell.scenario_file = c.at("scenario");
    cell.scenario_name = c.at("scenario_name");
    cell.seed = JsonInt<uint64_t>(c, "seed");
    for (const auto& o : c.at("options")) cell.options.emplace_back(o.at(0), o.at(1));
    sw.cells.push_back(std::move(cell));
  }
  for (const auto& p : j.at("plots")) sw.plots.push_back({p.at("x"), p.at("metric"), p.at("series")});
  if (j.contains("heatmaps")) {
    for (const auto& h : j.at("heatmaps")) {
      sw.heatmaps.push_back({h.at("x"), h.at("y"), h.at("metric"), h.at("ratio"), h.at("numerator"), h.at("denominator")});
    }
  }
  return sw;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw InputError(p.string(), 0, "cannot read");
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

// The cell's figures from its metrics.json; NaN where it has none (never converged).
std::vector<double> CellMetrics(const nlohmann::json& m) {
  std::vector<double> v;
  for (const Metric& metric : Metrics()) v.push_back(MetricValue(metric, m));
  return v;
}

std::string OptionValue(const Cell& c, const std::string& key) {
  for (const auto& [k, v] : c.options)
    if (k == key) return v;
  return "";
}

// One (configuration, scenario) group: its cells' figures and rate trials, seed by seed.
struct Group {
  const Cell* first = nullptr;
  std::vector<uint64_t> seeds;
  std::vector<std::vector<double>> values;                    // [cell][metric]
  std::vector<std::vector<std::pair<long, long>>> trials;     // [cell][metric]: rate metrics
};

// The metric's estimate and 95 % interval over a group: Wilson over the pooled trials
// for a rate, Student t over the seeds' values (NaN left out) otherwise.
Interval GroupInterval(const Group& g, size_t m) {
  if (Metrics()[m].rate) {
    long k = 0, n = 0;
    for (const auto& t : g.trials) k += t[m].first, n += t[m].second;
    return WilsonInterval(k, n);
  }
  std::vector<double> x;
  for (const auto& v : g.values) x.push_back(v[m]);
  return MeanInterval(x);
}

// The figures paired comparisons are made on, and the text of one.
const char* const kPairedMetrics[] = {"position_error_mean_m", "whole_run_position_error_mean_m", "convergence_time_s"};

std::string PairedText(const PairedComparison& c) {
  if (c.n < 2) return " - |";
  std::string s;
  AppendF(&s, " %+.3g [%+.3g, %+.3g], p %.2g / %.2g%s |", c.difference.estimate, c.difference.lo, c.difference.hi,
          c.t_p, c.wilcoxon_p, c.wilcoxon_exact ? "" : " (normal approx.)");
  return s;
}

// The key's values in the order the grid gives them (the cells are config-major).
std::vector<std::string> ValuesInOrder(const Sweep& sw, const std::string& key) {
  std::vector<std::string> out;
  for (const Cell& c : sw.cells) {
    const std::string v = OptionValue(c, key);
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  return out;
}

// Each heat map per scenario: a PNG, and its table for summary.md.
std::string HeatMaps(const fs::path& dir, const Sweep& sw, const std::map<std::pair<int, std::string>, Group>& groups,
                     const std::set<std::string>& scenario_names) {
  std::string md;
  for (const HeatMapPlot& hp : sw.heatmaps) {
    const size_t m = MetricIndex(hp.metric);
    for (const std::string& scenario : scenario_names) {
      // (x value, y value, ratio value) -> the group of cells
      std::map<std::tuple<std::string, std::string, std::string>, const Group*> by;
      for (const auto& [key, g] : groups) {
        if (key.second != scenario) continue;
        by[{OptionValue(*g.first, hp.x), OptionValue(*g.first, hp.y), OptionValue(*g.first, hp.ratio)}] = &g;
      }
      HeatMap map;
      map.x_values = ValuesInOrder(sw, hp.x);
      map.y_values = ValuesInOrder(sw, hp.y);
      map.x_label = hp.x;
      map.y_label = hp.y;
      map.title = scenario + ": " + hp.metric + ", " + hp.ratio.substr(hp.ratio.rfind('.') + 1) + " " + hp.numerator +
                  " / " + hp.denominator;
      map.note = "ratio of means paired by seed [95 % Fieller interval]; framed: the interval excludes 1";
      AppendF(&md, "\nHeat map (%s): %s with %s = %s over %s = %s, the ratio of the means over the seeds both runs "
                   "have the figure for [95 %% Fieller interval] (pairs)\n\n| %s \\ %s |",
              scenario.c_str(), hp.metric.c_str(), hp.ratio.c_str(), hp.numerator.c_str(), hp.ratio.c_str(),
              hp.denominator.c_str(), hp.y.c_str(), hp.x.c_str());
      for (const std::string& xv : map.x_values) AppendF(&md, " %s |", xv.c_str());
      md += "\n|---|";
      for (size_t i = 0; i < map.x_values.size(); ++i) md += "---|";
      md += "\n";
      for (const std::string& yv : map.y_values) {
        std::vector<HeatMapCell> row;
        AppendF(&md, "| %s |", yv.c_str());
        for (const std::string& xv : map.x_values) {
          const auto num = by.find({xv, yv, hp.numerator}), den = by.find({xv, yv, hp.denominator});
          std::vector<double> a, b;
          if (num != by.end() && den != by.end()) {
            for (size_t i = 0; i < num->second->seeds.size(); ++i)
              for (size_t k = 0; k < den->second->seeds.size(); ++k)
                if (num->second->seeds[i] == den->second->seeds[k]) {
                  a.push_back(num->second->values[i][m]);
                  b.push_back(den->second->values[k][m]);
                }
          }
          const Interval r = PairedRatioInterval(a, b);
          row.push_back({r.estimate, r.lo, r.hi, r.n});
          AppendF(&md, " %s (%ld) |", FormatInterval(r, "%.2f").c_str(), r.n);
        }
        md += "\n";
        map.cells.push_back(std::move(row));
      }
      std::string file = "heatmap_" + hp.metric + "_" + hp.x + "_" + hp.y;
      if (scenario_names.size() > 1) file += "_" + scenario;
      WriteHeatMapPng((dir / (file + ".png")).string(), map);
    }
  }
  return md;
}

// results.csv, summary.csv / .md and the plots, from the cells present in dir.
int Summarize(const fs::path& dir, const Sweep& sw) {
  std::string csv = "cell,config,scenario,seed";
  for (const std::string& k : sw.option_keys) csv += "," + k;
  for (const std::string& m : MetricNames()) csv += "," + m;
  csv += ",semloc_version,semloc_commit\n";  // of the build that ran the cell (its metrics.json)
  std::map<std::pair<int, std::string>, Group> groups;  // (config, scenario)
  int present = 0;
  for (const Cell& c : sw.cells) {
    const fs::path m = dir / "cells" / CellName(c.index) / "metrics.json";
    if (!PathExists(m)) continue;
    ++present;
    const nlohmann::json j = ReadJson(m);
    const std::vector<double> v = CellMetrics(j);
    AppendF(&csv, "%d,%d,%s,%llu", c.index, c.config, c.scenario_name.c_str(), static_cast<unsigned long long>(c.seed));
    for (const std::string& k : sw.option_keys) AppendF(&csv, ",\"%s\"", OptionValue(c, k).c_str());
    for (double x : v) AppendF(&csv, std::isnan(x) ? ",nan" : ",%.6g", x);
    const nlohmann::json made_by = j.value("semloc", nlohmann::json::object());
    csv += "," + made_by.value("version", std::string()) + "," + made_by.value("commit", std::string()) + "\n";
    Group& g = groups[{c.config, c.scenario_name}];
    if (!g.first) g.first = &c;
    g.seeds.push_back(c.seed);
    g.values.push_back(v);
    std::vector<std::pair<long, long>> t;
    for (const Metric& metric : Metrics()) t.push_back(metric.rate ? MetricTrials(metric, j) : std::pair<long, long>{0, 0});
    g.trials.push_back(std::move(t));
  }
  WriteFileAtomically((dir / "results.csv").string(), csv);
  // summary.json: the same figures structured, for `semloc report`.
  auto number = [](double v) { return std::isnan(v) ? nlohmann::json() : nlohmann::json(v); };
  nlohmann::json js = {{"format", "semloc-sweep-summary"}, {"version", 1}, {"name", sw.name},
                       {"cells_present", present}, {"cells", sw.cells.size()}, {"option_keys", sw.option_keys},
                       {"metrics", MetricNames()}};
  nlohmann::json jrows = nlohmann::json::array();
  for (const Cell& c : sw.cells) {
    const fs::path m = dir / "cells" / CellName(c.index) / "metrics.json";
    if (!PathExists(m)) continue;
    nlohmann::json row = {{"cell", CellName(c.index)}, {"config", c.config}, {"scenario", c.scenario_name}, {"seed", c.seed}};
    nlohmann::json opts = nlohmann::json::array(), vals = nlohmann::json::array();
    for (const std::string& k : sw.option_keys) opts.push_back(OptionValue(c, k));
    for (double x : CellMetrics(ReadJson(m))) vals.push_back(number(x));
    row["options"] = opts;
    row["values"] = vals;
    jrows.push_back(row);
  }
  js["results"] = jrows;
  std::string md, scsv = "config,scenario";
  for (const std::string& k : sw.option_keys) scsv += "," + k;
  scsv += ",seeds";
  for (const std::string& m : MetricNames()) scsv += "," + m + "," + m + "_lo95," + m + "_hi95";
  scsv += "\n";
  AppendF(&md, "Sweep %s: %d of %zu cells. Each figure: estimate [95 %% interval]. Rates (converged, kidnaps "
               "recovered) pool the seeds' trials, with a Wilson score interval; the other metrics are means over "
               "seeds with a Student t interval, error metrics over the runs that converged.\n\n| config | scenario |",
          sw.name.c_str(), present, sw.cells.size());
  for (const std::string& k : sw.option_keys) md += " " + k + " |";
  md += " seeds | converged | convergence time (s) | position error mean (m) | orientation error mean (rad) |"
        " whole-run position error (m) | kidnaps recovered | recovery time (s) |\n|";
  for (size_t i = 0; i < sw.option_keys.size() + 10; ++i) md += "---|";
  md += "\n";
  std::map<std::pair<int, std::string>, std::vector<Interval>> stats;
  for (const auto& [key, g] : groups) {
    std::vector<Interval> s;
    for (size_t m = 0; m < MetricNames().size(); ++m) s.push_back(GroupInterval(g, m));
    stats[key] = s;
    AppendF(&scsv, "%d,%s", key.first, key.second.c_str());
    AppendF(&md, "| %d | %s |", key.first, key.second.c_str());
    for (const std::string& k : sw.option_keys) {
      AppendF(&scsv, ",\"%s\"", OptionValue(*g.first, k).c_str());
      AppendF(&md, " %s |", OptionValue(*g.first, k).c_str());
    }
    AppendF(&scsv, ",%zu", g.values.size());
    AppendF(&md, " %zu |", g.values.size());
    for (const Interval& i : s)
      for (double x : {i.estimate, i.lo, i.hi}) AppendF(&scsv, std::isnan(x) ? ",nan" : ",%.6g", x);
    scsv += "\n";
    auto cellf = [&](const char* metric, const char* fmt) {
      std::string text = " ";  // appended, not concatenated: GCC 12's -Wrestrict false positive
      text += FormatInterval(s[MetricIndex(metric)], fmt);
      return text += " |";
    };
    md += cellf("converged", "%.2f") + cellf("convergence_time_s", "%.1f") + cellf("position_error_mean_m", "%.3f") +
          cellf("orientation_error_mean_rad", "%.4f") + cellf("whole_run_position_error_mean_m", "%.3f") +
          cellf("kidnaps_recovered", "%.2f") + cellf("kidnap_recovery_s", "%.1f") + "\n";
  }
  // Paired comparisons: every configuration against configuration 0 on the same scenario
  // and seeds (the seeds fix the world, the walk and the sensor noise, so the pairs share
  // everything but the options).
  if (sw.cells.size() > 0 && groups.size() > 1) {
    std::string paired;
    for (const auto& [key, g] : groups) {
      const auto base = groups.find({0, key.second});
      if (key.first == 0 || base == groups.end()) continue;
      AppendF(&paired, "| %d vs 0 | %s | ", key.first, key.second.c_str());
      std::vector<size_t> mine, theirs;  // cells with the same seed
      for (size_t i = 0; i < g.seeds.size(); ++i)
        for (size_t k = 0; k < base->second.seeds.size(); ++k)
          if (g.seeds[i] == base->second.seeds[k]) mine.push_back(i), theirs.push_back(k);
      AppendF(&paired, "%zu |", mine.size());
      for (const char* name : kPairedMetrics) {
        const size_t m = MetricIndex(name);
        std::vector<double> a, b;
        for (size_t i = 0; i < mine.size(); ++i) {
          a.push_back(g.values[mine[i]][m]);
          b.push_back(base->second.values[theirs[i]][m]);
        }
        paired += PairedText(ComparePaired(a, b));
      }
      paired += "\n";
    }
    if (!paired.empty()) {
      md += "\nPaired against configuration 0 (same scenario and seeds; pairs where both runs have the figure): mean "
            "difference [95 % paired t interval], then the two-sided p of the paired t test / of the Wilcoxon "
            "signed-rank test (exact).\n\n| configs | scenario | seeds | position error mean (m) | whole-run position "
            "error (m) | convergence time (s) |\n|---|---|---|---|---|---|\n" +
            paired;
    }
  }
  nlohmann::json jgroups = nlohmann::json::array();
  for (const auto& [key, g] : groups) {
    nlohmann::json opts = nlohmann::json::array(), ints = nlohmann::json::array();
    for (const std::string& k : sw.option_keys) opts.push_back(OptionValue(*g.first, k));
    for (const Interval& i : stats.at(key)) ints.push_back({number(i.estimate), number(i.lo), number(i.hi)});
    jgroups.push_back({{"config", key.first}, {"scenario", key.second}, {"options", opts},
                       {"seeds", g.values.size()}, {"intervals", ints}});
  }
  js["configurations"] = jgroups;
  js["schema_version"] = kSchemaVersion;  // docs/metrics.md
  js["semloc"] = ProvenanceJson();        // the build that summarized the cells
  js["interval"] = "95 %: Wilson over pooled trials for rates (converged, kidnaps_recovered), Student t over seeds otherwise";
  std::set<std::string> scenario_names;
  for (const auto& [key, st] : stats) scenario_names.insert(key.second);
  md += HeatMaps(dir, sw, groups, scenario_names);  // their PNGs, and their tables closing summary.md
  WriteFileAtomically((dir / "summary.json").string(), js.dump(1) + "\n");
  WriteFileAtomically((dir / "summary.csv").string(), scsv);
  WriteFileAtomically((dir / "summary.md").string(), md);
  // Plots: the metric's estimate and its interval against a numeric option, one line
  // per series value.
  const bool several_scenarios = scenario_names.size() > 1;
  for (const Plot& p : sw.plots) {
    const size_t m = MetricIndex(p.metric);
    std::map<std::string, Series> lines;
    for (const auto& [key, s] : stats) {
      const Cell& c = *groups.at(key).first;
      // Short labels: the key's last component, and the scenario only when there are several.
      const std::string short_key = p.series.substr(p.series.rfind('.') + 1);
      std::string label = p.series.empty() ? key.second : short_key + " = " + OptionValue(c, p.series);
      if (!p.series.empty() && several_scenarios) label += " (" + key.second + ")";
      Series& line = lines[label];
      line.label = label;
      char* end = nullptr;
      const std::string xv = OptionValue(c, p.x);
      const double x = std::strtod(xv.c_str(), &end);
      if (end == xv.c_str() || std::isnan(s[m].estimate)) continue;
      line.x.push_back(x);
      line.y.push_back(s[m].estimate);
      line.lo.push_back(s[m].lo);
      line.hi.push_back(s[m].hi);
    }
    std::vector<Series> series;
    for (auto& [label, line] : lines) {
      std::vector<size_t> order(line.x.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      const std::vector<double>& xs = line.x;  // clang 14 cannot capture a structured binding
      std::sort(order.begin(), order.end(), [&xs](size_t a, size_t b) { return xs[a] < xs[b]; });
      Series sorted;
      sorted.label = label;
      sorted.rgb = PaletteColour(series.size());
      for (size_t i : order) {
        sorted.x.push_back(line.x[i]), sorted.y.push_back(line.y[i]);
        sorted.lo.push_back(line.lo[i]), sorted.hi.push_back(line.hi[i]);
      }
      series.push_back(std::move(sorted));
    }
    const Metric& metric = Metrics()[m];
    PlotAxes axes{p.x, p.metric + (metric.unit == "1" ? "" : " (" + metric.unit + ")")};
    WriteLinePlotPng((dir / (p.metric + "_vs_" + p.x + ".png")).string(), series,
                     sw.name + ": " + p.metric + (metric.rate ? " (Wilson 95 % interval)" : " (mean, t 95 % interval)"),
                     axes);
  }
  return present;
}

}  // namespace

size_t CheckSweep(const std::string& path) { return LoadSweep(path).cells.size(); }

void ParseShard(const std::string& text, SweepArgs* a) {
  int i = -1, n = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n) {
    throw InputError("<command line>", 0, "--shard: expected I/N with 0 <= I < N, found '" + text + "'");
  }
  a->shard_index = i, a->shard_count = n;
}

int RunSweep(const SweepArgs& a) {
  const Sweep sw = LoadSweep(a.sweep);
  if (a.list) {
    for (const Cell& c : sw.cells) {
      std::printf("%s  %s  seed %llu ", CellName(c.index).c_str(), c.scenario_name.c_str(),
                  static_cast<unsigned long long>(c.seed));
      for (const auto& [k, v] : c.options) std::printf(" %s=%s", k.c_str(), v.c_str());
      std::printf("\n");
    }
    std::printf("semloc sweep %s: %zu cells\n", sw.name.c_str(), sw.cells.size());
    return 0;
  }
  const fs::path dir(a.output);
  PrepareOutputDirectory(a.output);  // a new or empty directory, or a sweep's
  std::error_code ec;
  fs::create_directories(dir / "cells", ec);
  if (ec) throw InputError(a.output, 0, "cannot create the sweep's output directory: " + ec.message());
  const std::string definition = SweepJson(sw).dump(1) + "\n";
  if (PathExists(dir / "sweep.json")) {
    std::ifstream f(dir / "sweep.json");
    const std::string old((std::istreambuf_iterator<char>(f)), {});
    if (old != definition) {
      throw InputError((dir / "sweep.json").string(), 0,
                       "this directory holds a different sweep; use another -o (or delete it)");
    }
  } else {
    WriteFileAtomically((dir / "sweep.json").string(), definition);
  }
  std::vector<const Cell*> todo;
  int mine = 0;
  for (const Cell& c : sw.cells) {
    if (c.index % a.shard_count != a.shard_index) continue;
    ++mine;
    if (!PathExists(dir / "cells" / CellName(c.index) / "metrics.json")) todo.push_back(&c);
  }
  const int jobs = std::max(1, a.jobs > 0 ? a.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  if (!a.quiet) {
    std::fprintf(stderr, "semloc sweep %s: %zu cells in all, %d in shard %d/%d, %zu to run (%d skipped as done), %d at once\n",
                 sw.name.c_str(), sw.cells.size(), mine, a.shard_index, a.shard_count, todo.size(),
                 mine - static_cast<int>(todo.size()), jobs);
  }
  std::atomic<size_t> next{0};
  Progress progress("semloc sweep " + sw.name, static_cast<long>(todo.size()), "cells", a.quiet);
  std::mutex mutex;
  std::string error;
  auto worker = [&] {
    for (size_t k; (k = next++) < todo.size();) {
      if (Interrupted()) break;  // the finished cells stay: the sweep resumes from them
      const Cell& c = *todo[k];
      const fs::path tmp = dir / "cells" / std::string(".").append(CellName(c.index)).append(".partial");
      try {
        fs::remove_all(tmp);
        RunScenarioInto(c.scenario_file, Overrides(c), tmp.string());
        fs::remove_all(dir / "cells" / CellName(c.index));
        fs::rename(tmp, dir / "cells" / CellName(c.index));  // a cell appears whole or not at all
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (error.empty()) error = "cell " + CellName(c.index) + ": " + e.what();
        next = todo.size();
      }
      progress.Advance();
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min<int>(jobs, static_cast<int>(todo.size())); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  progress.Finish();
  ThrowIfInterrupted();
  if (!error.empty()) throw InputError(a.sweep, 0, error);
  const int present = Summarize(dir, sw);
  if (!a.quiet) {
    std::printf("semloc sweep %s: %d of %zu cells in %s; wrote results.csv, summary.md, summary.csv%s\n",
                sw.name.c_str(), present, sw.cells.size(), a.output.c_str(), sw.plots.empty() ? "" : " and plots");
  }
  return 0;
}

int RunSweepMerge(const SweepMergeArgs& a) {
  if (a.shards.empty()) throw InputError("<command line>", 0, "expected shard directories");
  std::string definition;
  for (const std::string& s : a.shards) {
    std::ifstream f(fs::path(s) / "sweep.json");
    if (!f) throw InputError(s + "/sweep.json", 0, "not a sweep directory");
    const std::string d((std::istreambuf_iterator<char>(f)), {});
    if (!definition.empty() && d != definition) throw InputError(s + "/sweep.json", 0, "a different sweep than " + a.shards[0]);
    definition = d;
  }
  const Sweep sw = SweepFromJson(nlohmann::json::parse(definition));
  const fs::path out(a.output);
  std::vector<std::string> missing;
  std::map<int, fs::path> from;
  for (const Cell& c : sw.cells) {
    for (const std::string& s : a.shards) {
      const fs::path p = fs::path(s) / "cells" / CellName(c.index);
      if (PathExists(p / "metrics.json")) {
        from[c.index] = p;
        break;
      }
    }
    if (!from.count(c.index)) missing.push_back(CellName(c.index));
  }
  if (!missing.empty()) {
    std::string list;
    for (size_t i = 0; i < missing.size() && i < 10; ++i) list += (i ? ", " : "") + missing[i];
    throw InputError(a.shards[0], 0, std::to_string(missing.size()) + " cell(s) in no shard: " + list +
                                         (missing.size() > 10 ? ", ..." : ""));
  }
  PrepareOutputDirectory(a.output);  // a new or empty directory, or a sweep's
  fs::create_directories(out / "cells");
  for (const auto& [index, p] : from) {
    const fs::path dst = out / "cells" / CellName(index);
    if (fs::equivalent(p.parent_path(), out / "cells")) continue;
    fs::remove_all(dst);
    fs::copy(p, dst, fs::copy_options::recursive);
  }
  WriteFileAtomically((out / "sweep.json").string(), definition);
  Summarize(out, sw);
  if (!a.quiet) {
    std::printf("semloc sweep merge: %zu shard(s), %zu cells -> %s\n", a.shards.size(), sw.cells.size(),
                a.output.c_str());
  }
  return 0;
}

}  // namespace semloc::harness
