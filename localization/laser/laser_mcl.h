// Laser Monte-Carlo localization on an occupancy grid, as ROS AMCL does it: the
// likelihood-field beam model (Probabilistic Robotics 6.4: each beam endpoint scored by
// its distance to the nearest occupied cell, z_hit N(0, sigma_hit) + z_rand uniform) and
// the odometry motion model on the shared ParticleCloud (resampling, augmented-MCL
// injection of random free-space states, the heaviest-mode estimate:
// localization/mcl/particle_cloud.h), initialised either uniform over the free cells or
// within a radius and an angle window of given poses (the seed's Relo-Net seeding).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/rng.h"
#include "core/occupancy_grid.h"
#include "localization/mcl/particle_cloud.h"

namespace semloc {

struct LikelihoodFieldOptions {
  double sigma_hit_m = 0.2;  // AMCL's laser_sigma_hit default
  double z_hit = 0.95, z_rand = 0.05;
  double range_max_m = 30;
  // An endpoint in an unknown cell is neither a hit nor a miss: p = 1 / range_max_m
  // (Probabilistic Robotics 6.4: "unexplored space"). False: unknown cells are scored as
  // free ones, by their distance to the nearest occupied cell (AMCL's likelihood_field).
  bool unknown_space = false;
};

// Per-cell log p(endpoint) = log(z_hit N(d; 0, sigma_hit) + z_rand / range_max) of the
// distance d to the nearest occupied cell (ObstacleDistanceCells); endpoints off the
// grid score z_rand / range_max; with unknown_space, endpoints in unknown cells score
// 1 / range_max.
class LikelihoodField {
 public:
  LikelihoodField(const OccupancyGrid& grid, const LikelihoodFieldOptions& options);
  // Sum of log p over the n endpoints (ex, ey in the robot frame) for a robot at
  // (x, y, theta) in the world.
  double LogLikelihood(double x, double y, double theta, const float* ex, const float* ey, int n) const;
  // LogLikelihood of the particles [begin, end) of (x, y, theta) into out[i], bit for bit:
  // on an AVX2 machine eight particles at a time, each lane summing its particle's beams
  // in the same order with the same float operations (the table read by a gather).
  // With trig (only when HeadingsUnrotated()), the headings' cos and sin are its entries,
  // current for [begin, end).
  void LogLikelihoods(const double* x, const double* y, const double* theta, int begin, int end, const float* ex,
                      const float* ey, int n, double* out, const HeadingTrig* trig = nullptr) const;
  // The grid's yaw is +0: a heading in the grid's frame is the heading itself, bit for bit.
  bool HeadingsUnrotated() const { return frame_.origin_yaw == 0 && !std::signbit(frame_.origin_yaw); }
  // Each endpoint's log p into log_p[k], and near[k] = 1 when its cell is within near_m
  // of an occupied cell (an endpoint off the grid is not near); the sum of log_p[k] in
  // order is LogLikelihood's.
  void Terms(double x, double y, double theta, const float* ex, const float* ey, int n, float near_m, float* log_p,
             uint8_t* near) const;
  float DistanceM(int cx, int cy) const { return distance_[static_cast<size_t>(cy) * width_ + cx]; }
  double log_p_outside() const { return log_p_outside_; }

 private:
  OccupancyGrid frame_;  // geometry only (cells cleared)
  int width_ = 0, height_ = 0;
  float inv_resolution_ = 1;
  std::vector<float> distance_, log_p_;
  float log_p_outside_ = 0;
};

// The beam (ray-cast) model, Probabilistic Robotics Table 6.1 with AMCL's defaults
// (laser_model_type beam): each beam of range r against the range r* ray-cast from the
// pose on the grid to the first occupied cell (unknown cells do not stop a ray; r* =
// range_max when nothing is hit), p = z_hit N(r; r*, sigma_hit) + z_short lambda e^(-lambda
// r) [r < r*] + z_rand / range_max. Beams at or beyond range_max are not scored (as the
// likelihood field's). Per pose it walks the grid cell by cell (Amanatides & Woo), so it
// costs range / resolution steps per beam -- far more than the field's one lookup.
struct BeamModelOptions {
  double z_hit = 0.95, z_short = 0.1, z_rand = 0.05;
  double sigma_hit_m = 0.2, lambda_short = 0.1;  // 1/m
  double range_max_m = 30;
};

class BeamModel {
 public:
  BeamModel(const OccupancyGrid& grid, const BeamModelOptions& options);
  // Sum of log p over the n beams whose endpoints (ex, ey) are in the robot frame, cast
  // from the laser's origin (ox, oy) in the robot frame (LaserScan's mounting).
  double LogLikelihood(double x, double y, double theta, const float* ex, const float* ey, int n, double ox,
                       double oy) const;
  // The range from (x, y) along world heading `angle` to the first occupied cell's
  // boundary; range_max_m when none is within it.
  double RayCast(double x, double y, double angle) const;

 private:
  OccupancyGrid grid_;
  BeamModelOptions options_;
  double log_norm_ = 0;  // log(1 / (sqrt(2 pi) sigma_hit))
};

enum class LaserSensorModel { kLikelihoodField, kBeam };

// The laser sensor model's options (the filter's are FilterOptions).
struct LaserMclOptions {
  LaserSensorModel model = LaserSensorModel::kLikelihoodField;
  LikelihoodFieldOptions field;
  // kBeam: z_short and lambda_short; z_hit, z_rand, sigma_hit and range_max are field's.
  double z_short = 0.1, lambda_short = 0.1;
  int max_beams = 60;  // evenly spaced valid beams per scan (AMCL: laser_max_beams)
  // Beams are not independent (map and pose errors correlate them): the scan's
  // log-likelihood is scaled to count as this many independent beams.
  double independent_beams = 10;
  // AMCL's beam skipping (likelihood_field_prob, do_beamskip), for the likelihood field:
  // while the cloud is localized (PoseEstimate::localized), a beam whose endpoint lies
  // within beam_skip_distance_m of an occupied cell for no more than beam_skip_threshold
  // of the particles is left out -- it most likely hit something the map does not have
  // (a person, a door left open) -- unless at least beam_skip_error_threshold of the
  // beams would be (then the cloud may be wrong, and every beam counts). AMCL's
  // defaults; off as in AMCL.
  bool beam_skip = false;
  double beam_skip_distance_m = 0.5, beam_skip_threshold = 0.3, beam_skip_error_threshold = 0.9;

  bool IsValid(std::string* error) const;  // "Violated constraint: laser.max_beams >= 1"
};

// The laser sensor model as a part of its own (Beluga's composition): the likelihood
// field or the beam model over up to max_beams beams of each scan, scaled to
// independent_beams, with AMCL's beam skipping. It weighs any ParticleCloud: LaserMcl's,
// or the fused method's, which a SemanticMcl owns (localization/pipeline.h).
class LaserModel {
 public:
  // Throws std::invalid_argument when an option is invalid.
  LaserModel(const OccupancyGrid& grid, const LaserMclOptions& options);

  // w_i *= p(scan | x_i)^scale, scale = min(1, independent_beams / beams); false (nothing
  // changed) when the scan has no valid beam. The geometric-mean per-beam likelihood
  // feeds the cloud's augmented MCL under `channel` (ParticleCloud::SetLogWeights).
  bool Weigh(const LaserScan& scan, ParticleCloud* cloud, int channel = 0);

  struct ScanBeams {
    std::vector<float> ex, ey;  // endpoints in the robot frame; empty: no valid beam
    double ox = 0, oy = 0;      // the laser's origin in the robot frame (its mounting)
    double scale = 0;           // of the summed log-likelihood (independent_beams / beams)
  };
  ScanBeams Beams(const LaserScan& scan) const;
  // The same with another beam count and weighting than the model's.
  static ScanBeams Beams(const LaserScan& scan, int max_beams, double independent_beams);
  // The scan's log-likelihood at a pose as Weigh weighs it; NaN without a valid beam.
  double LogLikelihood(const ScanBeams& beams, double x, double y, double theta) const;
  // Geometric-mean per-beam likelihood of the last Weigh, weighted over particles: a
  // falling value says the robot may have been kidnapped.
  double mean_beam_likelihood() const { return mean_beam_likelihood_; }
  long skipped_beams() const { return skipped_beams_; }  // beam skipping: left out so far
  const LikelihoodField& field() const { return field_; }
  const LaserMclOptions& options() const { return options_; }

 private:
  // Weigh with beam skipping (the n endpoints in ex_, ey_; the cloud localized).
  bool WeighSkippingBeams(int n, ParticleCloud* cloud, int channel);

  LaserMclOptions options_;
  LikelihoodField field_;
  std::optional<BeamModel> beam_;  // kBeam
  std::vector<float> ex_, ey_;
  std::vector<double> mean_terms_, log_weights_;  // scratch of Weigh()
  std::vector<int> valid_beams_;
  double mean_beam_likelihood_ = 0;
  std::vector<float> beam_log_p_;    // beam skipping: per particle, per beam (scratch)
  std::vector<uint8_t> beam_near_;   // beam skipping: per particle, per beam (scratch)
  long skipped_beams_ = 0;
};

class LaserMcl {
 public:
  // Throws std::invalid_argument when an option is invalid.
  LaserMcl(const OccupancyGrid& grid, const FilterOptions& filter, const LaserMclOptions& options);

  void InitializeUniform();
  // Uniform within radius_m and +-half_angle_rad of (x, y, theta); with fraction < 1,
  // only that share of the particles (drawn at random) moves there. Weights uniform. With
  // fraction 1 the cloud is a fresh one (filter.initial_particles).
  void InitializeAround(double x, double y, double theta, double radius_m, double half_angle_rad,
                        double fraction = 1.0);
  // The same around several hypotheses: each moved particle goes to hypothesis k with
  // probability weight_k / sum of weights (one hypothesis: exactly the call above).
  void InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m, double half_angle_rad,
                        double fraction = 1.0);
  // Moves the particles of the mode Estimate() reports (ParticleCloud::HeaviestMode)
  // to within radius_m and +-half_angle_rad of `to`, keeping their weights (the mode's weight goes to `to`, the
  // other modes stay); returns how many moved.
  int MoveHeaviestMode(const PoseHypothesis& to, double radius_m, double half_angle_rad);
  void PredictOdometry(const OdomSample& previous, const OdomSample& current);
  // Weights from one scan; false (nothing changed) when it has no valid beam.
  bool Update(const LaserScan& scan);
  // The cloud's resampling policy, injecting uniform free-space states.
  bool ResampleIfNeeded();
  // Systematic resampling to n particles, whatever the ESS (n may differ from size()):
  // a filter can take its first scan with many particles and keep n of them.
  void ResampleTo(int n) { cloud_.ResampleTo(n); }
  PoseEstimate Estimate() const { return cloud_.Estimate(); }
  // Estimate() with hysteresis between modes, for a caller that reports a pose per scan:
  // the mode around `previous` (the pose reported last) unless another holds more than
  // filter.mode_switch_ratio times its weight, so that two look-alike modes of nearly
  // equal weight do not make the reported pose jump between them.
  PoseEstimate EstimateNear(const PoseEstimate& previous) const { return cloud_.EstimateNear(previous); }
  // The cloud's modes of at least min_mass, heaviest first (weight = mass, pose =
  // weighted mean; ParticleCloud::Modes).
  std::vector<PoseHypothesis> Modes(double min_mass) const { return cloud_.Modes(min_mass); }
  // The scan's log-likelihood at a pose as Update weighs it (the same beams, scaled to
  // independent_beams); NaN when the scan has no valid beam. To score one scan at many
  // poses, select its beams once (Beams) and score them (LogLikelihood).
  double ScanLogLikelihood(const LaserScan& scan, double x, double y, double theta) const;
  using ScanBeams = LaserModel::ScanBeams;
  ScanBeams Beams(const LaserScan& scan) const { return model_.Beams(scan); }
  // The same with another beam count and weighting than the filter's.
  static ScanBeams Beams(const LaserScan& scan, int max_beams, double independent_beams) {
    return LaserModel::Beams(scan, max_beams, independent_beams);
  }
  double LogLikelihood(const ScanBeams& beams, double x, double y, double theta) const {
    return model_.LogLikelihood(beams, x, y, theta);
  }
  // LaserModel's, of the last update.
  double mean_beam_likelihood() const { return model_.mean_beam_likelihood(); }
  long skipped_beams() const { return model_.skipped_beams(); }
  // Weights uniform, the states kept (the micro-benchmarks start every update from here).
  void ResetWeights() { cloud_.ResetWeights(); }
  int size() const { return cloud_.size(); }
  const std::vector<double>& x() const { return cloud_.x; }
  const std::vector<double>& y() const { return cloud_.y; }
  const std::vector<double>& theta() const { return cloud_.theta; }
  ParticleCloud* cloud() { return &cloud_; }
  const std::vector<double>& weights() const { return cloud_.w; }
  const LikelihoodField& field() const { return model_.field(); }
  const OccupancyGrid& grid() const { return grid_; }
  const FilterOptions& filter_options() const { return cloud_.options(); }
  const LaserMclOptions& options() const { return model_.options(); }

 private:
  void SampleFree(int i);
  void SampleAround(int i, const PoseHypothesis& h, double radius_m, double half_angle_rad);

  OccupancyGrid grid_;
  LaserModel model_;
  ParticleCloud cloud_;
  std::vector<int> free_cells_;
};

}  // namespace semloc
