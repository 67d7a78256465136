// Laser Monte-Carlo localization on an occupancy grid, as ROS AMCL does it: the
// likelihood-field beam model (Probabilistic Robotics 6.4: each beam endpoint scored by
// its distance to the nearest occupied cell, z_hit N(0, sigma_hit) + z_rand uniform),
// the odometry motion model, systematic resampling, optional augmented-MCL random
// particles (alpha_slow / alpha_fast), and initialisation either uniform over the free
// cells or within a radius and an angle window of a given pose (the seed's Relo-Net
// seeding). The estimate is the weighted mean of the particles within mode_radius_m of
// the heaviest neighbourhood found around the heaviest particles and particles picked
// by weight, so a multi-modal cloud reports its strongest mode, not the average of all.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/messages.h"
#include "core/rng.h"
#include "core/occupancy_grid.h"
#include "localization/mcl/particles.h"

namespace semloc {

struct LikelihoodFieldOptions {
  double sigma_hit_m = 0.2;  // AMCL's laser_sigma_hit default
  double z_hit = 0.95, z_rand = 0.05;
  double range_max_m = 30;
};

// Per-cell log p(endpoint) from a distance transform of the occupied cells
// (cv::distanceTransform, exact Euclidean); endpoints off the grid score z_rand only.
class LikelihoodField {
 public:
  LikelihoodField(const OccupancyGrid& grid, const LikelihoodFieldOptions& options);
  // Sum of log p over the n endpoints (ex, ey in the robot frame) for a robot at
  // (x, y, theta) in the world.
  double LogLikelihood(double x, double y, double theta, const float* ex, const float* ey, int n) const;
  float DistanceM(int cx, int cy) const { return distance_[static_cast<size_t>(cy) * width_ + cx]; }
  double log_p_outside() const { return log_p_outside_; }

 private:
  OccupancyGrid frame_;  // geometry only (cells cleared)
  int width_ = 0, height_ = 0;
  float inv_resolution_ = 1;
  std::vector<float> distance_, log_p_;
  float log_p_outside_ = 0;
};

struct LaserMclOptions {
  int particles = 2000;
  LikelihoodFieldOptions field;
  int max_beams = 60;  // evenly spaced valid beams per scan (AMCL: laser_max_beams)
  // Beams are not independent (map and pose errors correlate them): the scan's
  // log-likelihood is scaled to count as this many independent beams.
  double independent_beams = 10;
  double resample_ess = 0.5;
  OdometryNoise odometry;
  double alpha_slow = 0, alpha_fast = 0;  // 0: no random particles (plain MCL)
  double mode_radius_m = 1.0;             // particles within this of the best form the estimate
  // EstimateNear: the estimate leaves the mode reported last only when another holds
  // more than this many times its weight (1: always the heaviest, as Estimate()).
  double mode_switch_ratio = 1.0;
  uint64_t seed = 1;
  int threads = 1;  // of the measurement update; results do not depend on it
};

class LaserMcl {
 public:
  LaserMcl(const OccupancyGrid& grid, const LaserMclOptions& options);

  void InitializeUniform();
  // Uniform within radius_m and +-half_angle_rad of (x, y, theta); with fraction < 1,
  // only that share of the particles (drawn at random) moves there. Weights uniform.
  void InitializeAround(double x, double y, double theta, double radius_m, double half_angle_rad,
                        double fraction = 1.0);
  // The same around several hypotheses: each moved particle goes to hypothesis k with
  // probability weight_k / sum of weights (one hypothesis: exactly the call above).
  void InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m, double half_angle_rad,
                        double fraction = 1.0);
  // Moves the particles within mode_radius_m of (x, y) to within radius_m and
  // +-half_angle_rad of `to`, keeping their weights (the mode's weight goes to `to`, the
  // other modes stay); returns how many moved.
  int MoveMode(double x, double y, const PoseHypothesis& to, double radius_m, double half_angle_rad);
  void PredictOdometry(const OdomSample& previous, const OdomSample& current);
  // Weights from one scan; false (nothing changed) when it has no valid beam.
  bool Update(const LaserScan& scan);
  bool ResampleIfNeeded();
  // Systematic resampling to n particles, whatever the ESS (n may differ from size()):
  // a filter can take its first scan with many particles and keep n of them.
  void ResampleTo(int n);
  PoseEstimate Estimate() const;
  // Estimate() with hysteresis between modes, for a caller that reports a pose per scan:
  // the mode around `previous` (the pose reported last) unless another holds more than
  // options.mode_switch_ratio times its weight, so that two look-alike modes of nearly
  // equal weight do not make the reported pose jump between them.
  PoseEstimate EstimateNear(const PoseEstimate& previous) const;
  // The cloud's modes of at least min_mass, heaviest first (weight = mass): around
  // particles picked systematically by weight, the weighted mean within mode_radius_m.
  std::vector<PoseHypothesis> Modes(double min_mass) const;
  // The scan's log-likelihood at a pose as Update weighs it (the same beams, scaled to
  // independent_beams); NaN when the scan has no valid beam. To score one scan at many
  // poses, select its beams once (Beams) and score them (LogLikelihood).
  double ScanLogLikelihood(const LaserScan& scan, double x, double y, double theta) const;
  struct ScanBeams {
    std::vector<float> ex, ey;  // endpoints in the robot frame; empty: no valid beam
    double scale = 0;           // of the summed log-likelihood (independent_beams / beams)
  };
  ScanBeams Beams(const LaserScan& scan) const;
  // The same with another beam count and weighting than the filter's.
  static ScanBeams Beams(const LaserScan& scan, int max_beams, double independent_beams);
  double LogLikelihood(const ScanBeams& beams, double x, double y, double theta) const;
  // Geometric-mean per-beam likelihood of the last update, weighted over particles:
  // a falling value says the robot may have been kidnapped.
  double mean_beam_likelihood() const { return mean_beam_likelihood_; }
  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& theta() const { return theta_; }
  const std::vector<double>& weights() const { return w_; }
  const LikelihoodField& field() const { return field_; }

 private:
  void SampleFree(int i);
  void SampleAround(int i, const PoseHypothesis& h, double radius_m, double half_angle_rad);
  // The weighted mean pose (and weight) of the particles within mode_radius_m of (cx, cy).
  PoseEstimate Neighbourhood(double cx, double cy, double* mass) const;
  PoseEstimate StrongestMode(double* best_mass) const;
  // `count` particles picked systematically by weight (midpoints of the weight CDF).
  std::vector<int> SystematicPicks(int count) const;
  // Neighbourhood() of each candidate particle that no earlier candidate's covers
  // (weight = its mass), in the candidates' order.
  std::vector<PoseHypothesis> Clusters(const std::vector<int>& candidates) const;

  OccupancyGrid grid_;
  LaserMclOptions options_;
  LikelihoodField field_;
  Rng rng_;
  std::vector<int> free_cells_;
  std::vector<double> x_, y_, theta_, w_, log_w_;
  std::vector<float> ex_, ey_;
  std::vector<double> mean_terms_;  // scratch of Update()
  std::vector<int> valid_beams_;
  std::vector<int> resample_index_;
  std::array<std::vector<double>, 3> scratch_;  // of ResampleIfNeeded()
  AugmentedMcl augmented_;
  double mean_beam_likelihood_ = 0;
};

}  // namespace semloc
