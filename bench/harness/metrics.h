// The one table of a run's figures: name, unit, what it measures and where metrics.json
// holds it. `expect:` bounds, sweeps' results.csv / summary columns and plots, and
// docs/metrics.md (MetricsMarkdown, checked by a test) all read it, so a metric is added
// or renamed in one place.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/world/scenario.h"

namespace semloc::harness {

struct Metric {
  std::string name;         // as written in expect:, results.csv and plots
  std::string unit;         // "m", "rad", "s", "1" (a count or fraction)
  std::string description;  // one line, for docs/metrics.md
  // Where metrics.json holds it (a JSON pointer), or empty for a figure derived below.
  std::string json_pointer;
  bool bound = false;  // expect: may bound it (an upper bound: lower is better)
  // A share of trials (a 0/1 outcome per run, or recovered kidnaps of kidnaps): pooled
  // over runs with a Wilson interval, where other metrics get a Student t interval.
  bool rate = false;
};

const std::vector<Metric>& Metrics();
// nullptr when there is no metric of that name.
const Metric* FindMetric(const std::string& name);
// The metric's value in a run's metrics.json; NaN where the run has none (a figure after
// convergence of a run that never converged, a recovery time without kidnaps).
double MetricValue(const Metric& metric, const nlohmann::json& metrics_json);
// A rate metric's successes and trials in one run ({0, 0}: no trials, e.g. no kidnaps).
std::pair<long, long> MetricTrials(const Metric& metric, const nlohmann::json& metrics_json);

// The scenario's expect: block, validated against the table (unknown keys and metrics
// that cannot be bounded are errors naming file, line and key). `seeds` is its own key:
// how many seeds `semloc run --check` runs.
struct ExpectSpec {
  std::map<std::string, double> bounds;
  int seeds = 1;
};
ExpectSpec ReadExpect(const sim::Scenario& scenario);

// docs/metrics.md's table, generated from Metrics().
std::string MetricsMarkdown();

}  // namespace semloc::harness
