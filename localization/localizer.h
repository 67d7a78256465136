// What a localization method is: a Localizer takes each frame (IMU, odometry, detections,
// features, scan) and returns an estimate (pose, covariance, localized), timing its own
// stages under its own names. The built-in methods -- "semantic" (bearings of boxes,
// localization/semantic_localizer.h), "fused" (the same filter weighed by the laser too)
// and "laser" (AMCL-style laser MCL, localization/laser_localizer.h) -- are registered by
// name; MakeLocalizer makes the one PipelineOptions::method names. A Localizer never sees
// ground truth: its inputs are the map and the frames.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"
#include "core/stage_timer.h"
#include "localization/pipeline.h"

namespace semloc {

class Localizer {
 public:
  virtual ~Localizer() = default;
  virtual FrameEstimate Process(const SensorFrame& frame) = 0;
  // Every Process's stage timings so far, by the method's stage names.
  virtual const StageTimes& times() const = 0;
  // The particles as (x, y, weight): every k-th of them, k the smallest stride that keeps
  // at most max_count; empty before the first frame or for a method without particles.
  virtual std::vector<std::array<float, 3>> SampleParticles(int /*max_count*/) const { return {}; }
  // Guesses of a relocalizer that were not finite or not in the map's free space, and so
  // seeded nothing.
  virtual long rejected_relocalizer_modes() const { return 0; }
};

// What the harness knows of a method before it runs one.
struct LocalizerTraits {
  SensorStreams consumed;  // the streams Process reads: a source may leave out the others
  std::string features;    // what it localizes from: "none" (raw boxes), "synthetic", "akaze", "orb", "laser"
  bool feature_points = false;  // it tracks boxes by feature points
  std::string description;      // one line for the run's summary
  // The posterior Cramér-Rao bound's measurement model ("semantic" or "laser") when the
  // method's own noise model is one of the bound's; "" with why_no_bound otherwise.
  std::string bound_model, why_no_bound;
};

// A method, registered by name.
struct LocalizerEntry {
  std::function<std::unique_ptr<Localizer>(const FloorPlan& map, const PipelineOptions& options)> make;
  std::function<LocalizerTraits(const PipelineOptions& options, bool odometry_available)> traits;
  // The method's own checks of options (the parts it reads); *error as IsValid's.
  std::function<bool(const PipelineOptions& options, std::string* error)> valid;
};

// Adds (or replaces) a method; the built-ins are there from the start.
void RegisterLocalizer(const std::string& name, LocalizerEntry entry);
// The entry of name; nullptr when none is registered.
const LocalizerEntry* FindLocalizer(const std::string& name);
std::vector<std::string> LocalizerNames();  // sorted

// The method options.method names, made on map (options checked: std::invalid_argument
// when not valid, as CheckedOptions).
std::unique_ptr<Localizer> MakeLocalizer(const FloorPlan& map, const PipelineOptions& options);
// The traits of options.method (std::invalid_argument for an unknown method).
LocalizerTraits TraitsOf(const PipelineOptions& options, bool odometry_available);

// Every k-th particle of a cloud as (x, y, weight), as Localizer::SampleParticles.
std::vector<std::array<float, 3>> SampleCloud(const std::vector<double>& x, const std::vector<double>& y,
                                              const std::vector<double>& w, int max_count);

}  // namespace semloc
