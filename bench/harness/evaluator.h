// Errors of a run against ground truth (the evaluator is the only reader of truth).
// Convergence rule: the convergence time is the first frame time t_c from which the
// position error stays below 1.0 m and the orientation error below 0.3 rad for 10 s.
// "After convergence" statistics use the frames from t_c on, excluding each kidnap's
// recovery window (from the kidnap to the same rule holding again).
// With the filter's covariances, each frame also gets the position's predicted standard
// deviation sqrt(var_x + var_y) and its normalised estimation error squared,
// NEES = e^T P^-1 e of the 2D position error e against the position covariance P: for a
// consistent estimator its mean is 2 (its dimension); above 2 the filter is
// over-confident, below it under-confident (Bar-Shalom, Li & Kirubarajan 2001, 5.4.2).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/floor_plan.h"

namespace semloc::harness {

struct ErrorStats {
  double mean = 0, std = 0, rmse = 0, p95 = 0;
  size_t count = 0;
};

struct Evaluation {
  std::vector<double> t, position_error, orientation_error;
  std::vector<double> position_sigma, position_nees;  // with covariances; NEES NaN where P is singular
  std::optional<double> convergence_time_s;
  std::vector<std::optional<double>> kidnap_recovery_s;
  ErrorStats position, orientation;          // after convergence
  ErrorStats position_all, orientation_all;  // whole run
  ErrorStats position_sigma_stats, position_nees_stats;  // after convergence (frames with a finite NEES)
};

ErrorStats Stats(const std::vector<double>& v);

// covariances: per estimate, of (x, y, theta) (PoseEstimate::covariance); may be empty.
Evaluation Evaluate(const std::vector<GroundTruthPose>& truth, const std::vector<Eigen::Vector3d>& estimates,
                    const std::vector<KidnapEvent>& kidnaps, const std::vector<Eigen::Matrix3d>& covariances = {});

}  // namespace semloc::harness
