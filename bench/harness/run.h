// One run of a localization method on a scenario -- live on the simulator, or on a
// recorded dataset -- as `semloc run` does it, as a function: for callers that want the
// per-frame estimates, errors and timings rather than files (the Python module, tests).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/harness/evaluator.h"
#include "core/stage_timer.h"
#include "localization/localizer.h"
#include "sim/world/scenario.h"

namespace semloc::harness {

// A method of the caller's, run in place of the scenario's localization.method.
struct ExternalMethod {
  Localizer* localizer = nullptr;
  LocalizerTraits traits;  // consumed: the streams a live run simulates for it
  std::string name = "external";  // metrics.json's "method"
};

struct RunOutcome {
  std::vector<FrameEstimate> estimates;
  std::vector<GroundTruthPose> truth;  // the pose of each estimate's frame
  Evaluation eval;                     // per-frame errors, convergence and the statistics
  StageTimes times;                    // the method's stages
  nlohmann::json metrics;              // what metrics.json would hold
};

// dataset: replay it instead of simulating; method: run it instead of the scenario's.
RunOutcome RunScenario(const sim::Scenario& scenario, const std::string& dataset = "",
                       const ExternalMethod* method = nullptr);

}  // namespace semloc::harness
