// The metrics table: docs/metrics.md holds its generated table, expect: is validated
// against it, and every metric reads metrics.json the way the table says.
#include "bench/harness/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "core/error.h"
#include "test_util.h"

namespace semloc::harness {
namespace {

TEST(Metrics, DocsTableIsTheRegistry) {
  std::ifstream f(std::string(SEMLOC_SOURCE_DIR) + "/docs/metrics.md");
  const std::string doc((std::istreambuf_iterator<char>(f)), {});
  const std::string begin = "<!-- metrics-table -->\n", end = "<!-- /metrics-table -->";
  const size_t a = doc.find(begin), b = doc.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(doc.substr(a + begin.size(), b - a - begin.size()), MetricsMarkdown())
      << "docs/metrics.md's table differs from bench/harness/metrics.cc: paste MetricsMarkdown()'s";
}

TEST(Metrics, ValuesComeFromMetricsJsonAndAreNanWhereARunHasNone) {
  const nlohmann::json converged = nlohmann::json::parse(R"({
    "convergence_time_s": 4.5,
    "position_error_m": {"mean": 0.2, "rmse": 0.25, "p95": 0.4, "std": 0.1, "frames": 10},
    "orientation_error_rad": {"mean": 0.02, "rmse": 0.03, "p95": 0.05, "std": 0.01, "frames": 10},
    "whole_run": {"position_error_m": {"mean": 1.5}, "orientation_error_rad": {"mean": 0.3}},
    "position_sigma_m": {"mean": 0.1}, "position_nees": {"mean": 2.5},
    "kidnap_recovery_s": [3.0, null, 5.0]})");
  auto value = [](const char* name, const nlohmann::json& j) { return MetricValue(*FindMetric(name), j); };
  EXPECT_EQ(value("converged", converged), 1.0);
  EXPECT_EQ(value("convergence_time_s", converged), 4.5);
  EXPECT_EQ(value("position_error_p95_m", converged), 0.4);
  EXPECT_EQ(value("whole_run_orientation_error_mean_rad", converged), 0.3);
  EXPECT_EQ(value("position_nees_mean", converged), 2.5);
  EXPECT_NEAR(value("kidnaps_recovered", converged), 2.0 / 3, 1e-15);
  EXPECT_EQ(value("kidnap_recovery_s", converged), 4.0);
  const nlohmann::json never = nlohmann::json::parse(R"({
    "convergence_time_s": null,
    "position_error_m": {"mean": null, "rmse": null, "p95": null, "std": null, "frames": 0},
    "kidnap_recovery_s": []})");
  EXPECT_EQ(value("converged", never), 0.0);
  EXPECT_TRUE(std::isnan(value("convergence_time_s", never)));
  EXPECT_TRUE(std::isnan(value("position_error_mean_m", never)));
  EXPECT_TRUE(std::isnan(value("orientation_error_mean_rad", never)));  // absent
  EXPECT_TRUE(std::isnan(value("kidnaps_recovered", never)));
  EXPECT_EQ(FindMetric("no_such_metric"), nullptr);
}

TEST(Metrics, ExpectIsReadAgainstTheTable) {
  auto read = [](const std::string& expect) {
    std::string text = testing::RoomScenarioYaml();
    text.replace(text.find("expect: {}"), 10, "expect: " + expect);
    return ReadExpect(sim::ParseScenario(text, "room.yaml"));
  };
  const ExpectSpec e = read("{position_error_mean_m: 0.3, kidnap_recovery_s: 20, seeds: 3}");
  EXPECT_EQ(e.seeds, 3);
  ASSERT_EQ(e.bounds.size(), 2u);
  EXPECT_EQ(e.bounds.at("position_error_mean_m"), 0.3);
  EXPECT_EQ(read("{}").seeds, 1);
  auto error_of = [&](const std::string& expect) {
    try {
      read(expect);
    } catch (const InputError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("{position_eror_mean_m: 0.3}").find("key 'expect.position_eror_mean_m': not a metric"),
            std::string::npos);
  EXPECT_NE(error_of("{converged: 1}").find("key 'expect.converged': a metric expect: cannot bound"),
            std::string::npos);
  EXPECT_NE(error_of("{position_error_mean_m: -1}").find("expect.position_error_mean_m"), std::string::npos);
  EXPECT_NE(error_of("{seeds: 0}").find("expect.seeds"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("key 'expect': expected a map"), std::string::npos);
}

}  // namespace
}  // namespace semloc::harness
