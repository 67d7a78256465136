// A localization method in a shared library of the user's, compared with semloc's own
// without recompiling semloc: a scenario's
//
//   localization:
//     method: plugin
//     plugin: {library: path/to/libmy_method.so, options: {any: yaml}}
//
// loads the library (a path relative to the scenario file's folder) and runs the
// Localizer it makes, scored by the same evaluator as the built-in methods. The library
// defines one entry point with SEMLOC_LOCALIZER_PLUGIN (examples/dead_reckoning/ is a
// complete one):
//
//   std::unique_ptr<semloc::Localizer> Make(const semloc::FloorPlan& map,
//                                           const semloc::PipelineOptions& options,
//                                           const std::string& options_json) { ... }
//   SEMLOC_LOCALIZER_PLUGIN("my_method", Make, (semloc::SensorStreams{...}), "odometry")
//
// A plugin uses semloc's headers only (the interface and its vocabulary types are
// header-defined); it is built with the same compiler and standard library as semloc.
// The descriptor carries the plugin ABI version and the sizes of the types it passes; a
// library built against another version or with other layouts is refused with an error
// naming it, before any of its code but the entry point runs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "localization/localizer.h"

namespace semloc {

// Raised whenever a type the plugin interface passes changes its meaning or layout.
inline constexpr uint32_t kLocalizerPluginAbi = 1;

// The sizes of the types that cross the library boundary, as the plugin was compiled.
struct LocalizerPluginLayout {
  uint32_t localizer = sizeof(Localizer);
  uint32_t frame_estimate = sizeof(FrameEstimate);
  uint32_t sensor_frame = sizeof(SensorFrame);
  uint32_t pipeline_options = sizeof(PipelineOptions);
  uint32_t floor_plan = sizeof(FloorPlan);
  uint32_t string = sizeof(std::string);
  bool operator==(const LocalizerPluginLayout&) const = default;
};

using LocalizerPluginMake = std::unique_ptr<Localizer> (*)(const FloorPlan& map, const PipelineOptions& options,
                                                           const std::string& options_json);

struct LocalizerPlugin {
  uint32_t abi = kLocalizerPluginAbi;  // first, so that any version can read it
  LocalizerPluginLayout layout;
  const char* name = "";
  // Makes the method on the map. options: the scenario's common localization options
  // (filter.seed, filter.particles, init and prior); options_json: localization.plugin.
  // options as JSON text ("{}" when absent). Throws std::exception on options it refuses.
  LocalizerPluginMake make = nullptr;
  // The streams Process reads (a live run simulates only those) and what it localizes
  // from (metrics.json's "features").
  SensorStreams consumed;
  const char* features = "plugin";
};

// The entry point's name and type.
inline constexpr const char* kLocalizerPluginEntry = "semloc_localizer_plugin";
using LocalizerPluginEntry = const LocalizerPlugin* (*)();

// Loads the plugin at path once per process (and keeps it loaded); throws InputError
// naming path when it cannot be loaded, has no entry point, or was built for another ABI.
const LocalizerPlugin& LoadLocalizerPlugin(const std::string& path);

}  // namespace semloc

// Defines the entry point of a plugin library. NAME: a string; MAKE: a function as
// LocalizerPluginMake; CONSUMED: a SensorStreams (in parentheses); FEATURES: a string.
#define SEMLOC_LOCALIZER_PLUGIN(NAME, MAKE, CONSUMED, FEATURES)                                   \
  extern "C" __attribute__((visibility("default"))) const ::semloc::LocalizerPlugin*              \
  semloc_localizer_plugin() {                                                                      \
    static const ::semloc::LocalizerPlugin plugin = [] {                                           \
      ::semloc::LocalizerPlugin p;                                                                 \
      p.name = NAME;                                                                               \
      p.make = MAKE;                                                                               \
      p.consumed = CONSUMED;                                                                       \
      p.features = FEATURES;                                                                       \
      return p;                                                                                    \
    }();                                                                                           \
    return &plugin;                                                                                \
  }
