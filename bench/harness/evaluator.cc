#include "bench/harness/evaluator.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/angles.h"
#include "core/stage_timer.h"

namespace semloc::harness {
namespace {
constexpr double kConvergedPositionM = 1.0, kConvergedOrientationRad = 0.3, kHoldS = 10.0;

// First index >= from at which the errors stay converged for kHoldS (or to the end,
// if at least kHoldS remain... or the run ends converged).
std::optional<size_t> Converged(const Evaluation& e, size_t from) {
  const size_t n = e.t.size();
  size_t start = from;
  bool run = false;
  for (size_t i = from; i < n; ++i) {
    const bool ok = e.localized[i] && e.position_error[i] < kConvergedPositionM &&
                    e.orientation_error[i] < kConvergedOrientationRad;
    if (!ok) {
      run = false;
      continue;
    }
    if (!run) start = i, run = true;
    if (e.t[i] - e.t[start] >= kHoldS) return start;
  }
  if (run && e.t.back() - e.t[start] >= 0.5 * kHoldS) return start;
  return std::nullopt;
}
}  // namespace

ErrorStats Stats(const std::vector<double>& v) {
  ErrorStats s;
  s.count = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double ss = 0, sq = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean), sq += x * x;
  s.std = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  s.rmse = std::sqrt(sq / v.size());
  s.p95 = Percentile(v, 0.95);
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

Evaluation Evaluate(const std::vector<GroundTruthPose>& truth, const std::vector<Eigen::Vector3d>& est,
                    const std::vector<KidnapEvent>& kidnaps, const std::vector<Eigen::Matrix3d>& covariances,
                    const std::vector<bool>& localized) {
  Evaluation e;
  const bool with_covariance = !covariances.empty();
  for (size_t i = 0; i < truth.size() && i < est.size(); ++i) {
    e.t.push_back(truth[i].t);
    const Eigen::Vector2d d(est[i].x() - truth[i].position.x(), est[i].y() - truth[i].position.y());
    e.position_error.push_back(d.norm());
    e.orientation_error.push_back(std::abs(AngleDiff(est[i].z(), truth[i].yaw)));
    e.localized.push_back(localized.empty() || (i < localized.size() && localized[i]));
    if (!e.localized.back()) ++e.lost_frames_all;
    if (!with_covariance || i >= covariances.size()) continue;
    const Eigen::Matrix2d p = covariances[i].topLeftCorner<2, 2>();
    e.position_sigma.push_back(std::sqrt(std::max(0.0, p.trace())));
    const double det = p.determinant();
    e.position_nees.push_back(det > 1e-300 && std::isfinite(det) ? d.dot(p.inverse() * d) : NAN);
  }
  if (e.t.empty()) return e;
  std::vector<char> counted(e.t.size(), 0);
  const std::optional<size_t> c = Converged(e, 0);
  if (c) {
    e.convergence_time_s = e.t[*c] - e.t.front();
    for (size_t i = *c; i < e.t.size(); ++i) counted[i] = 1;
  }
  for (const KidnapEvent& k : kidnaps) {
    size_t from = 0;
    while (from < e.t.size() && e.t[from] < k.t) ++from;
    const std::optional<size_t> r = Converged(e, from);
    e.kidnap_recovery_s.push_back(r ? std::optional<double>(e.t[*r] - k.t) : std::nullopt);
    const size_t until = r ? *r : e.t.size();
    for (size_t i = from; i < until; ++i) counted[i] = 0;
  }
  std::vector<double> p, o, sigma, nees;
  for (size_t i = 0; i < e.t.size(); ++i) {
    if (!counted[i]) continue;
    if (!e.localized[i]) {
      ++e.lost_frames;
      continue;
    }
    if (e.position_error[i] > kConvergedPositionM) ++e.frames_over_1m;
    p.push_back(e.position_error[i]), o.push_back(e.orientation_error[i]);
    if (i < e.position_sigma.size()) sigma.push_back(e.position_sigma[i]);
    if (i < e.position_nees.size() && std::isfinite(e.position_nees[i])) nees.push_back(e.position_nees[i]);
  }
  e.position = Stats(p);
  e.orientation = Stats(o);
  e.position_sigma_stats = Stats(sigma);
  e.position_nees_stats = Stats(nees);
  e.position_all = Stats(e.position_error);
  e.orientation_all = Stats(e.orientation_error);
  return e;
}

FaultFigures EvaluateFault(const Evaluation& e, double t0, double t1) {
  FaultFigures f;
  std::vector<double> during, after;
  for (size_t i = 0; i < e.t.size(); ++i) {
    if (e.t[i] >= t0 && e.t[i] < t1) during.push_back(e.position_error[i]);
    if (e.t[i] >= t1 && e.t[i] < t1 + 10) after.push_back(e.position_error[i]);
  }
  f.during = Stats(during);
  f.after = Stats(after);
  if (!std::isfinite(t1) || e.t.empty() || e.t.back() < t1 + kFaultRecoveredForS) return f;
  // The first frame at or after t1 from which every frame within kFaultRecoveredForS is
  // below the bound (scanning backwards: the start of the current run of good frames).
  std::optional<size_t> start;
  for (size_t i = 0; i < e.t.size(); ++i) {
    if (e.t[i] < t1) continue;
    if (e.position_error[i] >= kFaultRecoveredM) {
      start.reset();
      continue;
    }
    if (!start) start = i;
    if (e.t[i] - e.t[*start] >= kFaultRecoveredForS - 1e-9) {
      f.recovery_s = e.t[*start] - t1;
      break;
    }
  }
  return f;
}

}  // namespace semloc::harness
