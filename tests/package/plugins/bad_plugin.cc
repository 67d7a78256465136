// A plugin semloc must refuse before running any of it: built for plugin ABI 999
// (BAD_ABI), or with a FrameEstimate of another size (BAD_LAYOUT).
#include <cstdlib>

#include "localization/plugin.h"

namespace {
std::unique_ptr<semloc::Localizer> Make(const semloc::FloorPlan&, const semloc::PipelineOptions&, const std::string&) {
  std::abort();  // never called: the descriptor is refused
}
}  // namespace

extern "C" __attribute__((visibility("default"))) const semloc::LocalizerPlugin* semloc_localizer_plugin() {
  static semloc::LocalizerPlugin plugin = [] {
    semloc::LocalizerPlugin p;
    p.name = "bad";
    p.make = Make;
#ifdef BAD_ABI
    p.abi = 999;
#endif
#ifdef BAD_LAYOUT
    p.layout.frame_estimate += 8;
#endif
    return p;
  }();
  return &plugin;
}
