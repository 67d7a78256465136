#include "core/stage_timer.h"

#include <algorithm>
#include <numeric>

namespace semloc {

void StageTimes::Touch(const std::string& stage) {
  if (std::find(order_.begin(), order_.end(), stage) == order_.end()) order_.push_back(stage);
}

std::vector<std::string> StageTimes::Stages() const {
  std::vector<std::string> out = order_;
  for (const auto& [name, v] : samples_)
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  return out;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double frac = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - frac) + v[i + 1] * frac : v.back();
}

StageStats StageTimes::Stats(const std::string& stage) const {
  StageStats s;
  auto it = samples_.find(stage);
  if (it == samples_.end() || it->second.empty()) return s;
  const auto& v = it->second;
  s.count = v.size();
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  s.p50_ms = Percentile(v, 0.5);
  s.p95_ms = Percentile(v, 0.95);
  s.max_ms = *std::max_element(v.begin(), v.end());
  return s;
}

}  // namespace semloc
