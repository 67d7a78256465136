// Errors of a run against ground truth (the evaluator is the only reader of truth).
// Convergence rule: the convergence time is the first frame time t_c from which the
// position error stays below 1.0 m and the orientation error below 0.3 rad for 10 s.
// "After convergence" statistics use the frames from t_c on, excluding each kidnap's
// recovery window (from the kidnap to the same rule holding again).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/floor_plan.h"

namespace semloc::harness {

struct ErrorStats {
  double mean = 0, std = 0, rmse = 0, p95 = 0;
  size_t count = 0;
};

struct Evaluation {
  std::vector<double> t, position_error, orientation_error;
  std::optional<double> convergence_time_s;
  std::vector<std::optional<double>> kidnap_recovery_s;
  ErrorStats position, orientation;          // after convergence
  ErrorStats position_all, orientation_all;  // whole run
};

ErrorStats Stats(const std::vector<double>& v);

Evaluation Evaluate(const std::vector<GroundTruthPose>& truth, const std::vector<Eigen::Vector3d>& estimates,
                    const std::vector<KidnapEvent>& kidnaps);

}  // namespace semloc::harness
