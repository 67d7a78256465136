#include "localization/plugin.h"

#include <dlfcn.h>

#include <map>
#include <mutex>

#include "core/error.h"

namespace semloc {
namespace {

std::string Describe(const LocalizerPluginLayout& l) {
  return "Localizer " + std::to_string(l.localizer) + ", FrameEstimate " + std::to_string(l.frame_estimate) +
         ", SensorFrame " + std::to_string(l.sensor_frame) + ", PipelineOptions " + std::to_string(l.pipeline_options) +
         ", FloorPlan " + std::to_string(l.floor_plan) + ", std::string " + std::to_string(l.string) + " bytes";
}

const LocalizerPlugin& Load(const std::string& path) {
  // A plugin's code (its Localizers' virtual functions) must outlive every object it
  // made: the library is never closed.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    throw InputError(path, 0, std::string("cannot load the localization plugin: ") + (why ? why : "dlopen failed"));
  }
  ::dlerror();
  void* symbol = ::dlsym(handle, kLocalizerPluginEntry);
  if (!symbol) {
    throw InputError(path, 0, std::string("not a semloc localization plugin: no entry point ") + kLocalizerPluginEntry +
                                  " (define it with SEMLOC_LOCALIZER_PLUGIN, localization/plugin.h)");
  }
  const LocalizerPlugin* plugin = reinterpret_cast<LocalizerPluginEntry>(symbol)();
  if (!plugin) throw InputError(path, 0, "the localization plugin's entry point returned no descriptor");
  if (plugin->abi != kLocalizerPluginAbi) {
    throw InputError(path, 0, "the localization plugin was built for plugin ABI " + std::to_string(plugin->abi) +
                                  ", this semloc loads ABI " + std::to_string(kLocalizerPluginAbi) +
                                  ": rebuild it against this semloc's headers");
  }
  const LocalizerPluginLayout mine;
  if (!(plugin->layout == mine)) {
    throw InputError(path, 0, "the localization plugin was built with other type layouts (" + Describe(plugin->layout) +
                                  "; this semloc: " + Describe(mine) + "): rebuild it against this semloc's headers");
  }
  if (!plugin->make) throw InputError(path, 0, "the localization plugin has no make function");
  return *plugin;
}

}  // namespace

const LocalizerPlugin& LoadLocalizerPlugin(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, const LocalizerPlugin*> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = loaded.find(path);
  if (it == loaded.end()) it = loaded.emplace(path, &Load(path)).first;
  return *it->second;
}

}  // namespace semloc
