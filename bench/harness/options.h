// Reads the scenario's `localization:` section into PipelineOptions (the thin YAML layer;
// the pipeline itself knows nothing of YAML). Unknown keys, wrong types and
// out-of-range values are errors naming file, line and key.
#pragma once

#include "localization/pipeline.h"
#include "sim/world/scenario.h"

namespace semloc::harness {

PipelineOptions ReadPipelineOptions(const sim::Scenario& scenario);

}  // namespace semloc::harness
