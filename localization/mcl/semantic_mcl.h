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
// Resampling, augmented MCL's injection of uniform free-space states when the
// measurement likelihood collapses (kidnap), and the pose estimate are the shared
// ParticleCloud's (localization/mcl/particle_cloud.h). Another sensor model may weigh
// the same particles (the fused method: LaserModel::Weigh on cloud(), augmented MCL's
// channel 1; the bearings feed channel 0).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/floor_plan.h"
#include "core/messages.h"
#include "core/rng.h"
#include "localization/mcl/particle_cloud.h"

namespace semloc {

enum class Fusion { kProduct, kGeometricMean };

// The bearing sensor model's and the IMU motion model's options (the filter's are
// FilterOptions).
struct SemanticMclOptions {
  Fusion fusion = Fusion::kProduct;
  double smoothing_lambda = 1.0;
  double bearing_sigma_rad = 0.05;
  double outlier_prob = 0.1;
  double max_range_m = 12.0;  // map objects farther than this are not candidates
  // Walls hide objects: a map object behind a wall, seen from the particle's square cell
  // of side occlusion_cell_m (the sight line from the cell's centre to the object's
  // centre, shortened by kOcclusionEndM at the object so that objects on and in walls
  // stay visible), is no candidate -- as if out of range. So do the footprints of the map
  // objects whose top is above occlusion_height_m (a closed door, a cupboard: taller than
  // the camera). Off: the seed's model, in which a bearing matches every same-class object
  // within max_range, walls or not.
  bool occlusion = false;
  double occlusion_cell_m = 0.25;
  double occlusion_height_m = 1.2;
  static constexpr double kOcclusionEndM = 0.02;
  // Negative information: a map object in range (with occlusion: in sight) that no bearing
  // of its class points at within miss_gate_rad was missed, by a detector that reports an
  // object with detection_prob; each such object costs log(1 - detection_prob). 0: off (the
  // seed's model, in which an object not seen says nothing). Meant with occlusion: without
  // it, objects behind walls count as missed.
  double detection_prob = 0;
  double miss_gate_rad = 0.2;
  // A bearing is predicted to the centre of the box the object's footprint projects to
  // (the midpoint of the azimuths its silhouette spans, as a detector's box centre is),
  // not to the object's centre; from a particle standing on the footprint the object is
  // no candidate (it projects to no box). The two differ most for a wide object seen
  // obliquely from near: 22.5 degrees for a 3 m board from 1.5 m at 45 degrees off its
  // normal. Off: the seed's model, the map object as a point at its centre.
  bool box_centre = false;
  // The detector's box-centre drift as a state of every particle: each map object's
  // drift is a first-order Gauss-Markov process (stationary sigma drift_sigma_rad, time
  // constant drift_tau_s) added to its bearings, and bearing_sigma_rad is the white rest.
  // Given a particle's poses the drifts are linear-Gaussian, so each particle carries a
  // Kalman filter of every object's drift (a Rao-Blackwellised particle filter): a
  // bearing is matched to the same-class object whose drift-corrected error is least,
  // weighed by its predictive density (drift variance plus white), and updates that
  // object's drift in that particle. LogLikelihood() at a bare pose uses the stationary
  // drift (mean 0, variance drift_sigma_rad^2). 0: off (the seed's model: every
  // bearing's error independent of the last frame's).
  double drift_sigma_rad = 0;
  double drift_tau_s = 1.0;
  // IMU motion model noise
  double gyro_noise_rad_sqrt_s = 0.02;
  // The gyro's z bias as a state of every particle: drawn N(0, gyro_bias_sigma) where a
  // particle is drawn, a random walk of gyro_bias_walk (rad/s/sqrt(s)) in each
  // prediction, and taken off the gyro's heading change (b T over a prediction of T s).
  // Particles whose bias is wrong turn away from the bearings and lose their weight, so
  // the cloud's biases follow the gyro's (an uncalibrated part, or a bias step). Both 0:
  // off (no state; gyro_noise alone absorbs a bias).
  double gyro_bias_sigma_rad_s = 0;
  double gyro_bias_walk_rad_s_sqrt_s = 0;
  double velocity_noise_m_s_sqrt_s = 0.25;
  double position_noise_m_sqrt_s = 0.03;
  double initial_speed_sigma_m_s = 0.1;

  bool IsValid(std::string* error) const;  // "Violated constraint: semantic.bearing_sigma_rad > 0"
};

struct BearingObservation {
  std::string class_name;
  double bearing_rad = 0;  // camera frame, counter-clockwise
};

class SemanticMcl {
 public:
  // Throws std::invalid_argument when an option is invalid.
  SemanticMcl(const FloorPlan& map, const FilterOptions& filter, const SemanticMclOptions& options);

  // The occlusion table's entries for a map (cells x objects; 0 without walls or objects),
  // and the most a filter builds (more is std::invalid_argument at construction).
  static double VisibilityTableEntries(const FloorPlan& map, const SemanticMclOptions& options);
  static constexpr double kMaxVisibilityEntries = 1 << 28;

  void InitializeUniform();
  void InitializeGaussian(double x, double y, double theta, double sigma_xy, double sigma_theta);
  // Uniform within radius_m and +-half_angle_rad of the hypotheses, shared by weight; with
  // fraction < 1 only that share of the particles moves (ParticleCloud::SeedAround).
  // Velocities (IMU) drawn as at initialisation.
  void InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m, double half_angle_rad,
                        double fraction = 1.0);

  // IMU samples since the previous call, t_from < t_i <= t_to (2D preintegration:
  // heading from gyro z, horizontal specific force rotated into the map frame).
  void PredictImu(const std::vector<ImuSample>& samples, double t_from, double t_to);
  // Odometry-frame poses of consecutive samples.
  void PredictOdometry(const OdomSample& previous, const OdomSample& current);
  // Weight update; returns false (and changes nothing) for an empty Z.
  bool Update(const std::vector<BearingObservation>& z);
  // The log-likelihood Update weighs a particle at (x, y, theta) by (to rounding).
  double LogLikelihood(const std::vector<BearingObservation>& z, double x, double y, double theta) const;
  // Of the last update: the weighted mean over particles of the per-bearing likelihood
  // relative to a uniform bearing (what augmented MCL averages); a falling value says
  // the robot may have been kidnapped. 0 with augmented MCL off.
  double mean_bearing_likelihood() const { return mean_bearing_likelihood_; }
  const SemanticMclOptions& options() const { return options_; }
  // The cloud's resampling policy, injecting uniform free-space states; true when it
  // resampled.
  bool ResampleIfNeeded();

  // The heaviest mode's weighted mean and covariance (ParticleCloud::Estimate); with
  // hysteresis against the pose reported last (EstimateNear, filter.mode_switch_ratio).
  PoseEstimate Estimate() const;
  PoseEstimate EstimateNear(const PoseEstimate& previous) const;
  // Weights uniform, the states kept (the micro-benchmarks start every update from here).
  void ResetWeights() { cloud_.ResetWeights(); }
  // Systematic resampling to n particles, whatever the ESS.
  void ResampleTo(int n) { cloud_.ResampleTo(n); }
  double EffectiveSampleSize() const { return cloud_.EffectiveSampleSize(); }
  int size() const { return cloud_.size(); }
  const std::vector<double>& x() const { return cloud_.x; }
  const std::vector<double>& y() const { return cloud_.y; }
  const std::vector<double>& theta() const { return cloud_.theta; }
  const std::vector<double>& weights() const { return cloud_.w; }
  const FilterOptions& filter_options() const { return cloud_.options(); }
  // drift_sigma_rad: particle i's Kalman filter of an object's drift (object: its index
  // in the map's objects), {mean, variance} in rad and rad^2; {0, 0} without.
  std::array<double, 2> Drift(int i, int object) const;
  // Particle i's gyro z bias (rad/s); 0 without the state.
  double GyroBias(int i) const;
  // The particles, for another sensor model to weigh (its own augmented-MCL channel).
  ParticleCloud* cloud() { return &cloud_; }

 private:
  void SampleFree(int i);
  // Particle i's states beyond the pose drawn afresh where the pose is: its drifts
  // (drift_sigma_rad) reset to the stationary prior, its gyro bias (gyro_bias_sigma_rad_s)
  // drawn from its prior. CarryDrift: the drifts of every particle carried T seconds on
  // (mean * phi, variance phi^2 P + sigma^2 (1 - phi^2), phi = exp(-T / tau)).
  void ResetStates(int i);
  void CarryDrift(double T);
  // The log of the outlier mixture's density of a bearing whose drift-corrected error
  // has cosine cos_error, with drift variance P (drift_sigma_rad); *inlier: the inlier
  // term's log alone.
  double DriftLogDensity(double cos_error, double P, double* inlier = nullptr) const;
  // The best cosine of observation k's bearing error over the map objects of class c
  // (ScoreRun's rule: out of range scores 0, an unknown class -1).
  double BestCosine(int c, double dx, double dy, double x, double y) const;
  // The unit direction from (x, y) to object j of class c as the bearing model predicts it
  // (its centre, or with box_centre its box's centre), and whether it is a candidate there
  // (in range, in sight where `seen` is the visibility row, and with box_centre not
  // standing on its footprint).
  bool CandidateDirection(int c, size_t j, double x, double y, const uint8_t* seen, double* vx, double* vy) const;
  // Per observation: its class index (-1: not in the map), cos and sin of its bearing.
  void Classify(const std::vector<BearingObservation>& z, std::vector<int>* cls, std::vector<double>* ca,
                std::vector<double>* sa) const;
  double TableLogLikelihood(double best) const;  // the table's value, as ScoreRun interpolates it
  // The negative information at (x, y) with heading (ct, st) = (cos, sin) theta, as ScoreRun adds it.
  double MissedLogLikelihood(const std::vector<int>& cls, const std::vector<double>& ca, const std::vector<double>& sa,
                             double x, double y, double ct, double st) const;
  // Log-likelihoods (times scale) of the m particles idx[0..m), which share an index
  // cell, into lw[idx[i]].
  void ScoreRun(const int* idx, int m, const std::vector<int>& class_ids, const std::vector<double>& cos_a,
                const std::vector<double>& sin_a, const std::vector<char>& needed_classes, double scale,
                double* lw);  // with drift_sigma_rad also the run's particles' drifts
  int CellKey(double x, double y) const;  // the particle's index cell, clamped one beyond the grid
  static constexpr int kBlock = 32;       // particles scored together
  void BuildIndex();
  void BuildLikelihoodTable();
  void BuildVisibility();  // with options_.occlusion
  // The visibility table's row of the cell holding (x, y) (clamped to the table).
  int VisibilityRow(double x, double y) const;

  FloorPlan map_;
  SemanticMclOptions options_;
  // map objects grouped by class (SoA)
  std::vector<std::string> class_names_;
  std::vector<std::vector<double>> obj_x_, obj_y_;
  std::vector<int> class_count_;  // objects per class
  // Per object id (class_offset_[c] + index in class c), for box_centre: cos and sin of
  // its yaw, its half extents along its own x and y.
  std::vector<double> box_cos_, box_sin_, box_a_, box_b_;
  // Spatial index: square cells of side max_range over the objects' bounding box; the
  // objects sorted by (cell, class). Objects of class c in cell k are
  // [cell_class_begin_[k * C + c], cell_class_begin_[k * C + c + 1]). A particle's
  // candidates are the 3 x 3 cells around it: every object within max_range.
  double cell_m_ = 12, grid_x0_ = 0, grid_y0_ = 0;
  int grid_w_ = 1, grid_h_ = 1;
  std::vector<double> sorted_x_, sorted_y_;
  std::vector<int> sorted_id_;     // object ids (class_offset_[c] + index in class c)
  std::vector<int> class_offset_;  // the first id of each class
  std::vector<int> cell_class_begin_;
  // Occlusion (options_.occlusion): visible_[row * objects_ + id] is 1 when the object is
  // in sight from the cell of that row; empty without occlusion (or without walls).
  std::vector<uint8_t> visible_;
  double vis_x0_ = 0, vis_y0_ = 0, vis_cell_m_ = 1;
  int vis_w_ = 0, vis_h_ = 0, objects_ = 0;
  // The per-observation log-likelihood as a function of the best cosine (BuildLikelihoodTable).
  static constexpr int kLikelihoodNodes = 4096;
  double floor_ = -1, table_step_inv_ = 1, log_uniform_ = 0;
  std::vector<double> table_;
  Eigen::Vector2d lo_, hi_;  // bounding box of the walls
  ParticleCloud cloud_;  // x, y, theta, vx, vy
  // drift_sigma_rad: the cloud's block of each particle's drift means (objects_ of them,
  // by object id) then their variances; -1 without.
  int drift_block_ = -1;
  int gyro_bias_block_ = -1;  // the block of each particle's gyro z bias; -1 without the state
  std::vector<double> log_weights_;                    // scratch of Update()
  std::vector<int> particle_key_, order_, key_begin_;  // scratch of Update(): particles by cell
  std::vector<double> mean_terms_;                     // scratch of Update()
  double mean_bearing_likelihood_ = 0;
};

}  // namespace semloc
