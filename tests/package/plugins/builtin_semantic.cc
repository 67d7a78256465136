// semloc's own semantic method, made through the plugin path: the plugin asks the host
// program's registry for it (the semloc program exports its symbols to plugins). The
// ctest package.consumer checks that its estimate.tum is the in-tree run's, byte for
// byte; docs/plugins.md has what the plugin path costs.
#include "localization/plugin.h"

namespace {

std::unique_ptr<semloc::Localizer> Make(const semloc::FloorPlan& map, const semloc::PipelineOptions& options,
                                        const std::string& /*options_json*/) {
  semloc::PipelineOptions o = options;
  o.method = "semantic";
  o.feature_points = true;  // the plugin method's options turn the semantic front end off
  return semloc::MakeLocalizer(map, o);
}

semloc::SensorStreams Reads() {
  semloc::SensorStreams s;  // what the semantic method reads with the IMU, not the laser or images
  s.images = s.laser = false;
  return s;
}

}  // namespace

SEMLOC_LOCALIZER_PLUGIN("builtin_semantic", Make, Reads(), "synthetic")
