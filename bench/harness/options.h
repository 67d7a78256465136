// Reads the scenario's `localization:` section into PipelineOptions (the thin YAML layer;
// the pipeline itself knows nothing of YAML). Unknown keys, wrong types and
// out-of-range values are errors naming file, line and key.
#pragma once

#include <memory>

#include "localization/pipeline.h"
#include "localization/reloc/relocation_net.h"
#include "sim/world/scenario.h"

namespace semloc::harness {

PipelineOptions ReadPipelineOptions(const sim::Scenario& scenario);

// Relocation-Net as the laser relocalizer's predictor: the scans as its input image,
// its answer as the prediction. semloc run and semloc reloc eval / replay use this one.
Relocalizer::Predictor RelocationNetPredictor(std::shared_ptr<const RelocationNet> net);
// The same for a net the caller keeps alive while the predictor is used.
Relocalizer::Predictor RelocationNetPredictor(const RelocationNet& net);

}  // namespace semloc::harness
