// Per-stage wall-clock timing: every pipeline stage runs under a ScopedStageTimer and
// reports give mean, p50, p95 and max per stage.
#pragma once

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace semloc {

struct StageStats {
  double mean_ms = 0, p50_ms = 0, p95_ms = 0, max_ms = 0;
  size_t count = 0;
};

class StageTimes {
 public:
  void Add(const std::string& stage, double ms) { samples_[stage].push_back(ms); }
  // Stages in the order they were first recorded.
  std::vector<std::string> Stages() const;
  StageStats Stats(const std::string& stage) const;

 private:
  std::map<std::string, std::vector<double>> samples_;
  mutable std::vector<std::string> order_;
  friend class ScopedStageTimer;
  void Touch(const std::string& stage);
};

class ScopedStageTimer {
 public:
  ScopedStageTimer(StageTimes* times, std::string stage)
      : times_(times), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {
    times_->Touch(stage_);
  }
  ~ScopedStageTimer() {
    const auto end = std::chrono::steady_clock::now();
    times_->Add(stage_, std::chrono::duration<double, std::milli>(end - start_).count());
  }
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

 private:
  StageTimes* times_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
};

// Percentile by linear interpolation between order statistics (q in [0, 1]).
double Percentile(std::vector<double> values, double q);

}  // namespace semloc
