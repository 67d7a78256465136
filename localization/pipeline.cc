#include "localization/pipeline.h"

#include <cmath>

#include "core/error.h"
#include "localization/localizer.h"

namespace semloc {

bool PipelineOptions::CommonValid(std::string* error) const {
  if (!filter.IsValid(error)) return false;
  for (const double v : {prior_x, prior_y, prior_theta})
    if (!std::isfinite(v)) return ViolatedConstraint(error, "pipeline", "prior_x, prior_y, prior_theta finite");
  if (!(prior_sigma_xy > 0) || !std::isfinite(prior_sigma_xy)) return ViolatedConstraint(error, "pipeline", "prior_sigma_xy > 0");
  if (!(prior_sigma_theta >= 0) || !std::isfinite(prior_sigma_theta)) {
    return ViolatedConstraint(error, "pipeline", "prior_sigma_theta >= 0");
  }
  return true;
}

bool PipelineOptions::LaserValid(std::string* error) const {
  if (!laser.IsValid(error)) return false;
  if (!(laser_height_m >= 0) || !std::isfinite(laser_height_m)) {
    return ViolatedConstraint(error, "pipeline", "laser_height_m >= 0");
  }
  if (!(laser_grid_resolution_m > 0) || !std::isfinite(laser_grid_resolution_m)) {
    return ViolatedConstraint(error, "pipeline", "laser_grid_resolution_m > 0");
  }
  return true;
}

bool PipelineOptions::IsValid(std::string* error) const {
  const LocalizerEntry* entry = FindLocalizer(method);
  if (!entry) return ViolatedConstraint(error, "pipeline", "method is a registered method (found '" + method + "')");
  return CommonValid(error) && (!entry->valid || entry->valid(*this, error));
}

}  // namespace semloc
