#include "bench/harness/metrics.h"

#include <cmath>

#include "core/csv.h"
#include "sim/world/yaml_section.h"

namespace semloc::harness {

const std::vector<Metric>& Metrics() {
  // Order: the columns of a sweep's results.csv and summary.
  static const std::vector<Metric> k = {
      {"converged", "1",
       "1 when the run converged (localized, position error < 1 m and orientation error < 0.3 rad, for 10 s), else 0",
       "", false, true},
      {"convergence_time_s", "s", "time from the first frame to convergence; none when the run never converged",
       "/convergence_time_s", true},
      {"position_error_mean_m", "m", "mean position error after convergence (kidnap recoveries excluded)",
       "/position_error_m/mean", true},
      {"position_error_rmse_m", "m", "RMS position error after convergence", "/position_error_m/rmse", true},
      {"position_error_p95_m", "m", "95th percentile of the position error after convergence",
       "/position_error_m/p95", true},
      {"position_error_max_m", "m", "largest position error of a localized frame after convergence",
       "/position_error_m/max", true},
      {"lost_frames", "1",
       "frames after convergence (kidnap recoveries excluded) in which the filter was not localized: no mode held "
       "filter.localized_mass of the weight",
       "/lost_frames", true},
      {"frames_over_1m", "1", "localized frames after convergence with a position error above 1 m", "/frames_over_1m",
       true},
      {"orientation_error_mean_rad", "rad", "mean absolute orientation error after convergence",
       "/orientation_error_rad/mean", true},
      {"whole_run_position_error_mean_m", "m", "mean position error over every frame, before convergence too",
       "/whole_run/position_error_m/mean", true},
      {"whole_run_orientation_error_mean_rad", "rad", "mean orientation error over every frame",
       "/whole_run/orientation_error_rad/mean", true},
      {"kidnaps_recovered", "1", "share of the run's kidnaps after which the filter converged again; none without kidnaps",
       "", false, true},
      {"kidnap_recovery_s", "s", "mean time from a kidnap to convergence, over the recovered kidnaps", "", true},
      {"fault_recovery_s", "s",
       "the longest recovery over the run's faults: from a fault's end until the position error stays below 0.5 m "
       "for 2 s; none when a fault never recovers or the run has no fault that ends",
       "", true},
      {"fault_position_error_mean_m", "m", "the largest of the faults' mean position errors while they last", "",
       true},
      {"fault_position_error_max_m", "m", "the largest position error while a fault lasts", "", true},
      {"position_sigma_mean_m", "m",
       "the filter's own position uncertainty after convergence: mean of sqrt(var_x + var_y) of the estimate's mode",
       "/position_sigma_m/mean", false},
      {"position_nees_mean", "1",
       "mean normalised estimation error squared of the position after convergence; 2 for a consistent filter, "
       "above 2 over-confident",
       "/position_nees/mean", false},
      {"pcrlb_position_rms_m", "m",
       "RMS of the posterior Cramér-Rao bound on the position from convergence on (semantic runs without kidnaps or "
       "faults)",
       "/pcrlb_position_rms_m", false},
      {"efficiency_position", "1",
       "RMS position error after convergence over the bound's RMS: 1 is as good as any estimator could be",
       "/efficiency_position", true},
      {"efficiency_orientation", "1", "the same for the orientation", "/efficiency_orientation", true},
  };
  return k;
}

const Metric* FindMetric(const std::string& name) {
  for (const Metric& m : Metrics())
    if (m.name == name) return &m;
  return nullptr;
}

double MetricValue(const Metric& metric, const nlohmann::json& j) {
  auto number = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
  if (!metric.json_pointer.empty()) {
    const nlohmann::json::json_pointer p(metric.json_pointer);
    return j.contains(p) ? number(j.at(p)) : NAN;
  }
  if (metric.name == "converged") return j.at("convergence_time_s").is_number() ? 1.0 : 0.0;
  if (metric.name.rfind("fault_", 0) == 0) {
    if (!j.contains("faults") || j.at("faults").empty()) return NAN;
    double worst = -INFINITY;
    bool ended = false;
    for (const auto& f : j.at("faults")) {
      if (metric.name == "fault_recovery_s") {
        if (f.at("duration_s").is_null()) continue;  // lasts to the end: nothing to recover from
        ended = true;
        if (!f.at("recovery_s").is_number()) return NAN;  // never recovered: no figure, a bound fails
        worst = std::max(worst, f.at("recovery_s").get<double>());
      } else {
        const auto& v = f.at("/position_error_during_m"_json_pointer / (metric.name == "fault_position_error_mean_m" ? "mean" : "max"));
        if (v.is_number()) worst = std::max(worst, v.get<double>());
      }
    }
    if (metric.name == "fault_recovery_s" && !ended) return NAN;
    return std::isfinite(worst) ? worst : NAN;
  }
  const nlohmann::json& k = j.at("kidnap_recovery_s");
  int recovered = 0;
  double sum = 0;
  for (const auto& v : k)
    if (v.is_number()) ++recovered, sum += v.get<double>();
  if (metric.name == "kidnaps_recovered") return k.empty() ? NAN : static_cast<double>(recovered) / k.size();
  if (metric.name == "kidnap_recovery_s") return recovered > 0 ? sum / recovered : NAN;
  return NAN;
}

std::pair<long, long> MetricTrials(const Metric& metric, const nlohmann::json& j) {
  if (metric.name == "converged") return {j.at("convergence_time_s").is_number() ? 1 : 0, 1};
  if (metric.name == "kidnaps_recovered") {
    long recovered = 0;
    for (const auto& v : j.at("kidnap_recovery_s")) recovered += v.is_number() ? 1 : 0;
    return {recovered, static_cast<long>(j.at("kidnap_recovery_s").size())};
  }
  return {0, 0};
}

ExpectSpec ReadExpect(const sim::Scenario& s) {
  ExpectSpec spec;
  const YAML::Node node = s.expect && s.expect.IsMap() ? s.expect : YAML::Node(YAML::NodeType::Map);
  sim::YamlSection e(node, "expect", s.file, s.overridden);
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (key == "seeds") continue;
    const Metric* m = FindMetric(key);
    if (!m) e.Fail(key, "not a metric (docs/metrics.md lists them)");
    if (!m->bound) e.Fail(key, "a metric expect: cannot bound (expect: bounds are maxima of error and time metrics)");
    double v = 0;
    e.GetNonNegative(key, &v);
    spec.bounds[key] = v;
  }
  e.Get("seeds", &spec.seeds, 1);
  e.Finish();
  return spec;
}

std::string MetricsMarkdown() {
  std::string t =
      "| metric | unit | `expect:` | metrics.json | sweep interval | what it measures |\n|---|---|---|---|---|---|\n";
  for (const Metric& m : Metrics()) {
    AppendF(&t, "| `%s` | %s | %s | %s | %s | %s |\n", m.name.c_str(), m.unit.c_str(), m.bound ? "yes" : "—",
            m.json_pointer.empty() ? "derived" : ("`" + m.json_pointer + "`").c_str(),
            m.rate ? "Wilson, pooled trials" : "Student t, over seeds", m.description.c_str());
  }
  return t;
}

}  // namespace semloc::harness
