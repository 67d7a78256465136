// The free functions under ParticleCloud (particle_cloud.h): the odometry motion model,
// systematic resampling, normalisation of log-weights, the augmented-MCL injection rate,
// the weighted pose, and the thread pool of the measurement updates.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "core/messages.h"
#include "core/rng.h"

namespace semloc {

struct PoseEstimate {
  double x = 0, y = 0, theta = 0;
  double position_spread_m = 0;  // weighted std of the position of every particle the estimate weighs
  // Of (x, y, theta) in the estimate's mode (ParticleCloud::Estimate); zero where the
  // estimate is not a filter's.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // The share of the cloud's weight in the estimate's mode (1: one mode holds it all);
  // 0 where the estimate is not a filter's.
  double mode_mass = 0;
  // The filter is localized: its estimate's mode holds at least
  // FilterOptions::localized_mass of the weight. False: the cloud is spread over several
  // places (or none), the pose is no more than its heaviest guess and the frame is
  // "lost" (the evaluator counts it apart from the errors); false where the estimate is
  // not a filter's.
  bool localized = false;
};

// One guess of where the robot is (a relocalizer's mode), with its share of the
// particles when a filter is seeded around several.
struct PoseHypothesis {
  double x = 0, y = 0, theta = 0;
  double weight = 1;
};

// Probabilistic Robotics Table 5.6 (sample_motion_model_odometry): the motion between
// two odometry-frame poses applied to each particle with noise alpha1..alpha4.
struct OdometryNoise {
  double alpha1 = 0.05, alpha2 = 0.02, alpha3 = 0.05, alpha4 = 0.02;
};
// The particles' draws are those of a serial loop for any `threads` (ParallelBlocks).
void SampleOdometryMotion(const OdomSample& previous, const OdomSample& current, const OdometryNoise& noise,
                          Rng* rng, std::vector<double>* x, std::vector<double>* y, std::vector<double>* theta,
                          int threads = 1);

// A pose at odometry sample `from` moved by the odometry's motion up to `to` (no noise):
// the relative motion in from's frame applied in the pose's frame. The weight is kept.
PoseHypothesis ApplyOdometry(const PoseHypothesis& pose, const OdomSample& from, const OdomSample& to);

double EffectiveSampleSize(const std::vector<double>& w);

// Runs body(begin, end) over [0, n) split into `threads` contiguous blocks on a
// persistent worker pool, the calling thread taking the first; threads <= 1 (or n small,
// or the pool busy with another caller) runs it inline. For loops whose iterations are
// independent: the result is the same for any thread count.
void ParallelBlocks(int n, int threads, const std::function<void(int, int)>& body);

// ParallelBlocks with `per` draws of rng->Normal() for each of the n particles:
// body(begin, end, z) finds particle i's at z[per * i] ... z[per * i + per - 1]. They are
// bit for bit the draws of a serial loop that makes them particle by particle, for any
// thread count (Rng::PlanNormals).
void ParallelBlocksWithNormals(int n, int per, Rng* rng, int threads,
                               const std::function<void(int, int, const double*)>& body);

// Systematic (low-variance) resampling: indices of the `count` particles to keep.
void SystematicResample(const std::vector<double>& w, Rng* rng, std::vector<int>* indices, int count);

// Normalises w from log-weights (max-shifted); uniform when they are all -inf or NaN.
// Returns false in that degenerate case.
bool NormalizeFromLog(const std::vector<double>& log_w, std::vector<double>* w, int threads = 1);

// Augmented MCL (Probabilistic Robotics Table 8.3): short- and long-term averages of the
// measurement likelihood; 1 - w_fast / w_slow of the resampled particles are replaced by
// random ones. alpha_fast = 0 disables it.
class AugmentedMcl {
 public:
  AugmentedMcl(double alpha_slow, double alpha_fast) : alpha_slow_(alpha_slow), alpha_fast_(alpha_fast) {}
  bool enabled() const { return alpha_fast_ > 0; }
  void Observe(double mean_likelihood);
  double InjectionProbability() const;
  void Reset() { w_slow_ = w_fast_ = 0; }

 private:
  double alpha_slow_, alpha_fast_;
  double w_slow_ = 0, w_fast_ = 0;
};

// sqrt of the weighted mean squared distance from the weighted mean position (w sums to
// 1): PoseEstimate::position_spread_m.
double PositionSpread(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w);

}  // namespace semloc
