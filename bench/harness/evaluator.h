// Errors of a run against ground truth (the evaluator is the only reader of truth).
// Convergence rule: the convergence time is the first frame time t_c from which the
// filter stays localized (PoseEstimate::localized: one mode holds the majority of the
// weight), with a position error below 1.0 m and an orientation error below 0.3 rad,
// for 10 s. "After convergence" statistics use the frames from t_c on, excluding each
// kidnap's recovery window (from the kidnap to the same rule holding again) and the
// frames the filter reports lost (not localized), which are counted instead: a spread
// cloud's heaviest guess is not a pose the filter claims.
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
  double mean = 0, std = 0, rmse = 0, p95 = 0, max = 0;
  size_t count = 0;
};

struct Evaluation {
  std::vector<double> t, position_error, orientation_error;
  std::vector<double> position_sigma, position_nees;  // with covariances; NEES NaN where P is singular
  std::vector<bool> localized;                        // per frame (all true when not given)
  std::optional<double> convergence_time_s;
  std::vector<std::optional<double>> kidnap_recovery_s;
  ErrorStats position, orientation;          // after convergence
  ErrorStats position_all, orientation_all;  // whole run
  ErrorStats position_sigma_stats, position_nees_stats;  // after convergence (frames with a finite NEES)
  // Frames the filter reported lost: after convergence (kidnap recoveries excluded), and
  // over the whole run.
  size_t lost_frames = 0, lost_frames_all = 0;
  // Localized frames after convergence with a position error above 1 m: the filter
  // claimed a pose that far off.
  size_t frames_over_1m = 0;
};

ErrorStats Stats(const std::vector<double>& v);

// A fault over [t0, t1) (t1 may be infinite: to the end of the run): the position error
// during it, over the 10 s after it ends, and the recovery time: from t1 to the first
// frame from which the position error stays below kFaultRecoveredM for
// kFaultRecoveredForS (none when it never does, or the fault lasts to the end).
inline constexpr double kFaultRecoveredM = 0.5, kFaultRecoveredForS = 2.0;
struct FaultFigures {
  ErrorStats during, after;
  std::optional<double> recovery_s;
};
FaultFigures EvaluateFault(const Evaluation& evaluation, double t0, double t1);

// covariances: per estimate, of (x, y, theta) (PoseEstimate::covariance); may be empty.
// localized: per estimate, PoseEstimate::localized; empty: every frame localized.
Evaluation Evaluate(const std::vector<GroundTruthPose>& truth, const std::vector<Eigen::Vector3d>& estimates,
                    const std::vector<KidnapEvent>& kidnaps, const std::vector<Eigen::Matrix3d>& covariances = {},
                    const std::vector<bool>& localized = {});

}  // namespace semloc::harness
