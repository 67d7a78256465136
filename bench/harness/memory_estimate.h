// What a command will hold in memory, estimated from the scenario before it starts, so
// that a run which would need more than kMemoryBudgetBytes says so (and why) up front
// instead of growing until the machine swaps. The per-item figures are measured on this
// project's own runs (docs/architecture.md, "Resource bounds"); they are estimates, good
// to a factor of about 1.5, not limits.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/dataset.h"
#include "sim/world/scenario.h"

namespace semloc::harness {

inline constexpr double kMemoryBudgetBytes = 4.0 * (1ull << 30);  // 4 GiB

struct MemoryEstimate {
  std::vector<std::pair<std::string, double>> parts;  // what, bytes
  double total() const;
  // "about 9.3 GiB (per-frame results 8.1 GiB, particles 1.2 GiB)"
  std::string Describe() const;
};

// `semloc run` live: per-frame results and the particle set (particles: the larger of
// filter.particles and filter.initial_particles).
MemoryEstimate EstimateRunMemory(const sim::Scenario& scenario, int particles);
// `semloc sim`: CSV, the dataset's text, held until it is written, with the simulation's
// own; binary, only the ground truth's text (sensors.bin is written as the frames come).
MemoryEstimate EstimateSimMemory(const sim::Scenario& scenario, DatasetMeta::Storage storage = DatasetMeta::Storage::kCsv);
// `semloc run --dataset DIR`: the per-frame results and the parsed ground truth (the
// reader streams the sensor streams, CSV or sensors.bin).
MemoryEstimate EstimateReplayMemory(const std::string& dataset_dir);

// Prints "warning: COMMAND needs about ... -- more than the 4 GiB budget" to stderr when
// the estimate is over the budget; nothing otherwise.
void WarnIfOverBudget(const std::string& command, const MemoryEstimate& estimate);

}  // namespace semloc::harness
