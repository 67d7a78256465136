// Monte-Carlo localization on a semantic floor plan from bearing angles (the seed's
// §IV-D). State per particle: x, y, theta and the planar velocity vx, vy (the IMU motion
// model integrates acceleration). Structure-of-arrays storage.
//
// Measurement Z = {(c_k, alpha_k)}: each bearing is matched to the same-class map object
// of maximum likelihood (seed Eq. 4). The bearing likelihood is a von Mises density with
// kappa = 1 / sigma^2 (the circular Gaussian), so the maximum over objects needs no
// atan2: it is the largest cos(error) = d_k . (m - p) / |m - p| with d_k the observed
// direction. A uniform outlier component eps / (2 pi) keeps a false positive from
// killing the true hypothesis. Joint likelihood: the product (Eq. 2, sum of logs) or the
// weighted geometric mean (Eq. 3; with equal weights lambda_i = 1 it is the geometric
// mean, and smoothing_lambda tempers it further: (prod p_k)^(lambda / K)).
// Systematic resampling when ESS < resample_ess_fraction * N. Augmented MCL
// (alpha_slow / alpha_fast) injects uniform particles when the measurement likelihood
// collapses (kidnap). Pose estimate: weighted mean, circular mean for theta.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"
#include "core/rng.h"
#include "localization/mcl/particles.h"

namespace semloc {

enum class Fusion { kProduct, kGeometricMean };

struct MclOptions {
  int particles = 2000;
  Fusion fusion = Fusion::kProduct;
  double smoothing_lambda = 1.0;
  double bearing_sigma_rad = 0.05;
  double outlier_prob = 0.1;
  double max_range_m = 12.0;  // map objects farther than this are not candidates
  double resample_ess_fraction = 0.5;
  // IMU motion model noise
  double gyro_noise_rad_sqrt_s = 0.02;
  double velocity_noise_m_s_sqrt_s = 0.25;
  double position_noise_m_sqrt_s = 0.03;
  double initial_speed_sigma_m_s = 0.1;
  // odometry motion model (Probabilistic Robotics Table 5.6)
  double odom_alpha1 = 0.05, odom_alpha2 = 0.02, odom_alpha3 = 0.05, odom_alpha4 = 0.02;
  // augmented MCL (Probabilistic Robotics Table 8.3); alpha_fast = 0 disables injection
  double alpha_slow = 0.001, alpha_fast = 0.1;
  uint64_t seed = 1;
  // Threads of the measurement update (particles split in contiguous blocks; every
  // particle's weight is computed the same way, so results do not depend on it).
  int threads = 1;
};

struct BearingObservation {
  std::string class_name;
  double bearing_rad = 0;  // camera frame, counter-clockwise
};

class SemanticMcl {
 public:
  SemanticMcl(const FloorPlan& map, const MclOptions& options);

  void InitializeUniform();
  void InitializeGaussian(double x, double y, double theta, double sigma_xy, double sigma_theta);

  // IMU samples since the previous call, t_from < t_i <= t_to (2D preintegration:
  // heading from gyro z, horizontal specific force rotated into the map frame).
  void PredictImu(const std::vector<ImuSample>& samples, double t_from, double t_to);
  // Odometry-frame poses of consecutive samples.
  void PredictOdometry(const OdomSample& previous, const OdomSample& current);
  // Weight update; returns false (and changes nothing) for an empty Z.
  bool Update(const std::vector<BearingObservation>& z);
  // Systematic resampling if ESS is low; returns true when it resampled.
  bool ResampleIfNeeded();

  PoseEstimate Estimate() const;
  double EffectiveSampleSize() const;
  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::vector<double>& theta() const { return theta_; }
  const std::vector<double>& weights() const { return w_; }

 private:
  void SampleFreeSpace(int i);
  // Log-likelihoods (times scale) of the m particles idx[0..m), which share an index
  // cell, into lw[idx[i]].
  void ScoreRun(const int* idx, int m, const std::vector<int>& class_ids, const std::vector<double>& cos_a,
                const std::vector<double>& sin_a, const std::vector<char>& needed_classes, double scale,
                double* lw) const;
  int CellKey(double x, double y) const;  // the particle's index cell, clamped one beyond the grid
  static constexpr int kBlock = 32;       // particles scored together
  void BuildIndex();
  void BuildLikelihoodTable();

  FloorPlan map_;
  MclOptions options_;
  Rng rng_;
  // map objects grouped by class (SoA)
  std::vector<std::string> class_names_;
  std::vector<std::vector<double>> obj_x_, obj_y_;
  std::vector<int> class_count_;  // objects per class
  // Spatial index: square cells of side max_range over the objects' bounding box; the
  // objects sorted by (cell, class). Objects of class c in cell k are
  // [cell_class_begin_[k * C + c], cell_class_begin_[k * C + c + 1]). A particle's
  // candidates are the 3 x 3 cells around it: every object within max_range.
  double cell_m_ = 12, grid_x0_ = 0, grid_y0_ = 0;
  int grid_w_ = 1, grid_h_ = 1;
  std::vector<double> sorted_x_, sorted_y_;
  std::vector<int> cell_class_begin_;
  // The per-observation log-likelihood as a function of the best cosine (BuildLikelihoodTable).
  static constexpr int kLikelihoodNodes = 4096;
  double floor_ = -1, table_step_inv_ = 1, log_uniform_ = 0;
  std::vector<double> table_;
  Eigen::Vector2d lo_, hi_;  // bounding box of the walls
  // particles (SoA)
  std::vector<double> x_, y_, theta_, vx_, vy_, w_;
  std::vector<double> log_weights_;  // scratch of Update()
  std::vector<int> resample_index_;  // scratch of ResampleIfNeeded()
  std::vector<int> particle_key_, order_, key_begin_;  // scratch of Update(): particles by cell
  std::vector<double> like_, mean_terms_;              // scratch of Update()
  std::array<std::vector<double>, 5> scratch_;         // scratch of ResampleIfNeeded()
  AugmentedMcl augmented_;
};

}  // namespace semloc
