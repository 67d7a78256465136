#include "localization/localizer.h"

#include <map>
#include <mutex>
#include <stdexcept>

#include "core/error.h"
#include "localization/laser_localizer.h"
#include "localization/plugin.h"
#include "localization/semantic_localizer.h"

namespace semloc {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, LocalizerEntry> entries;
};

// The built-in methods.
Registry& TheRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    for (const bool fuse : {false, true}) {
      r->entries[fuse ? "fused" : "semantic"] = {
          [fuse](const FloorPlan& map, const PipelineOptions& o) -> std::unique_ptr<Localizer> {
            return std::make_unique<SemanticLocalizer>(map, o, fuse);
          },
          [fuse](const PipelineOptions& o, bool odometry) { return SemanticLocalizer::Traits(o, odometry, fuse); },
          [fuse](const PipelineOptions& o, std::string* error) { return SemanticLocalizer::Valid(o, error, fuse); }};
    }
    r->entries["laser"] = {
        [](const FloorPlan& map, const PipelineOptions& o) -> std::unique_ptr<Localizer> {
          return std::make_unique<LaserLocalizer>(map, o);
        },
        [](const PipelineOptions& o, bool) { return LaserLocalizer::Traits(o); },
        [](const PipelineOptions& o, std::string* error) { return LaserLocalizer::Valid(o, error); }};
    // A user's method from a shared library (localization/plugin.h).
    r->entries["plugin"] = {
        [](const FloorPlan& map, const PipelineOptions& o) -> std::unique_ptr<Localizer> {
          const LocalizerPlugin& plugin = LoadLocalizerPlugin(o.plugin_library);
          std::unique_ptr<Localizer> made;
          try {
            made = plugin.make(map, o, o.plugin_options);
          } catch (const InputError&) {
            throw;
          } catch (const std::exception& e) {
            throw InputError(o.plugin_library, 0, std::string("the plugin refused its options: ") + e.what());
          }
          if (!made) throw InputError(o.plugin_library, 0, "the plugin made no localizer");
          return made;
        },
        [](const PipelineOptions& o, bool) {
          const LocalizerPlugin& plugin = LoadLocalizerPlugin(o.plugin_library);
          LocalizerTraits t;
          t.consumed = plugin.consumed;
          t.features = plugin.features ? plugin.features : "plugin";
          t.description = std::string("plugin ") + (plugin.name ? plugin.name : "") + " (" + o.plugin_library + ")";
          t.why_no_bound = "a plugin's noise model is its own: no bound is computed for it (method: plugin)";
          return t;
        },
        [](const PipelineOptions& o, std::string* error) {
          return !o.plugin_library.empty() || ViolatedConstraint(error, "pipeline", "plugin_library given for method plugin");
        }};
    return r;
  }();
  return *registry;
}

const LocalizerEntry& EntryOf(const std::string& name) {
  const LocalizerEntry* e = FindLocalizer(name);
  if (!e) throw std::invalid_argument("no localization method '" + name + "' is registered");
  return *e;
}

}  // namespace

void RegisterLocalizer(const std::string& name, LocalizerEntry entry) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.entries[name] = std::move(entry);
}

const LocalizerEntry* FindLocalizer(const std::string& name) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.entries.find(name);
  return it == r.entries.end() ? nullptr : &it->second;  // entries are never removed: the pointer stays
}

std::vector<std::string> LocalizerNames() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, entry] : r.entries) names.push_back(name);
  return names;
}

std::unique_ptr<Localizer> MakeLocalizer(const FloorPlan& map, const PipelineOptions& options) {
  CheckedOptions(options);
  return EntryOf(options.method).make(map, options);
}

LocalizerTraits TraitsOf(const PipelineOptions& options, bool odometry_available) {
  return EntryOf(options.method).traits(options, odometry_available);
}

std::vector<std::array<float, 3>> SampleCloud(const std::vector<double>& x, const std::vector<double>& y,
                                              const std::vector<double>& w, int max_count) {
  std::vector<std::array<float, 3>> out;
  if (x.empty() || max_count < 1) return out;
  const size_t n = x.size(), stride = (n + static_cast<size_t>(max_count) - 1) / static_cast<size_t>(max_count);
  for (size_t i = 0; i < n; i += stride) out.push_back({static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(w[i])});
  return out;
}

}  // namespace semloc
