// The particle filter both methods share (Beluga's composition, one of each part):
//   storage     structure-of-arrays x, y, theta and weights, with optional velocity
//               columns vx, vy (the IMU motion model's state);
//   resampling  systematic (low-variance) when ESS < resample_ess_fraction * N
//               (Probabilistic Robotics Table 4.4; Doucet et al.'s ESS criterion);
//   size        fixed, or KLD-adaptive (Fox, IJRR 2003; AMCL's min/max_particles,
//               kld_err, kld_z): each resampling keeps as many particles as the bins the
//               posterior occupies call for;
//   injection   augmented MCL (Probabilistic Robotics Table 8.3): after resampling,
//               each particle is replaced with probability max(0, 1 - w_fast / w_slow)
//               by a state from the filter's random-state sampler (its map's free space);
//   estimate    of the posterior: the particles a measurement has weighed (augmented
//               MCL's injected states join it once the next measurement weighs them,
//               so that they cannot become the estimate on their own, nor make a
//               converged cloud look spread): the weighted mean and covariance of the
//               heaviest mode, so that a
//               multi-modal cloud reports its strongest mode rather than the average of
//               all; with hysteresis (EstimateNear) so that look-alike modes of nearly
//               equal weight do not make the reported pose jump. A mode is either a
//               neighbourhood of mode_radius_m (the default) or one of AMCL's pf_kdtree
//               clusters (FilterOptions::estimator).
// The sensor models (SemanticMcl's bearing likelihood, LaserMcl's likelihood field) and
// the motion models live in the filters that own a cloud; they write the states and the
// log-likelihoods, the cloud does the rest.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "localization/mcl/particles.h"

namespace semloc {

// What the estimate's modes are.
enum class ModeEstimator {
  // The particles within mode_radius_m of a centre; centres: the heaviest particles and
  // particles picked systematically by weight, each not within mode_radius_m of an
  // earlier one. The default: on corridors it measured 5-6x lower errors than kClusters.
  kNeighbourhood,
  // AMCL's pf_kdtree clusters: cells of cluster_cell_xy_m x cluster_cell_xy_m x
  // cluster_cell_theta_rad, touching cells (keys within 1; theta around the circle,
  // which AMCL does not wrap) joined. A cloud stretched along a corridor is one chain of
  // cells, and its mean lies off the peak (docs/results.md).
  kClusters,
};

// Options every particle filter here shares, whatever its sensor model. Defaults are
// AMCL's (resampling, odometry noise, augmented MCL's rates) where it has one.
struct FilterOptions {
  int particles = 2000;
  // The first measurement after every (re-)initialisation of all particles is taken with
  // this many, then `particles` of them are kept (ResampleIfNeeded); 0: `particles`.
  // A large first cloud covers a global or multi-modal prior densely at the cost of
  // one large update.
  int initial_particles = 0;
  double resample_ess_fraction = 0.5;  // resample when ESS < this * particles; > 1: every update
  OdometryNoise odometry;              // Probabilistic Robotics Table 5.6
  // Augmented MCL's short- and long-term likelihood averages; alpha_fast = 0: no injection.
  double alpha_slow = 0.001, alpha_fast = 0.1;
  // Inject only while the estimate is not localized (a cloud spread over several places,
  // or none): a localized cloud keeps its particles however its likelihood averages
  // move. False: the book's augmented MCL, which injects whenever w_fast < w_slow.
  bool inject_only_when_lost = false;
  ModeEstimator estimator = ModeEstimator::kNeighbourhood;
  // kNeighbourhood: a mode's particles are within this of its centre; either kind: a
  // localized mode's position standard deviation is at most this.
  double mode_radius_m = 1.0;
  // kClusters: AMCL's pf_kdtree cell sizes.
  double cluster_cell_xy_m = 0.5;
  double cluster_cell_theta_rad = 10 * kPi / 180;
  // EstimateNear: the estimate leaves the mode reported last only when another holds
  // more than this many times its weight (1: always the heaviest).
  double mode_switch_ratio = 1.0;
  // The estimate is localized (PoseEstimate::localized) when its mode holds at least
  // this share of the weight, a majority, so that two look-alike places of equal weight
  // are reported lost instead of as one far pose, and its position's standard deviation
  // sqrt(var_x + var_y) is at most mode_radius_m, so that a kClusters chain of cells
  // spread along a corridor (or over a whole building) is no single place either.
  double localized_mass = 0.5;
  // KLD-adaptive size: each resampling keeps n = KldParticles(k) particles, within
  // [kld_min_particles, particles], k the cells (cluster_cell_xy_m x cluster_cell_xy_m x
  // cluster_cell_theta_rad) a systematic resample of `particles` occupies. Off: always
  // `particles`. Defaults: AMCL's (min_particles 500, kld_err 0.01, kld_z 0.99 -- AMCL
  // passes 0.99 as the normal quantile itself, where Fox's delta = 0.01 would be 2.326).
  bool kld = false;
  int kld_min_particles = 500;
  double kld_epsilon = 0.01, kld_z = 0.99;
  uint64_t seed = 1;
  // Threads of the measurement updates (particles in contiguous blocks; every particle's
  // value is computed the same way and sums run in particle order: results do not
  // depend on it).
  int threads = 1;

  // Ceres' pattern: false, and *error says which constraint ("filter.particles >= 1"),
  // when an option is out of its domain.
  bool IsValid(std::string* error) const;
};

// Fox's bound: the samples that keep the KL divergence between the sample-based and the
// true posterior below epsilon with probability given by the normal quantile z, for a
// posterior over k bins: (k - 1) / (2 epsilon) (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k -
// 1))) z)^3, rounded up; 0 for k <= 1.
int KldParticles(int k, double epsilon, double z);

// Each particle's heading's cos and sin, kept between the stages that read them: the
// IMU motion model, the measurement updates and the estimate take them of the same
// headings, and resampling carries them with the particles. An entry is taken again
// whenever its heading's bits are not those it was taken of, so whatever moves a heading
// need tell no one, and the values are std::cos's and std::sin's, bit for bit. One
// cloud's cache is not for concurrent stages; ParallelBlocks' blocks take their own
// entries.
class HeadingTrig {
 public:
  // n entries; new ones are empty. Call before blocks take entries.
  void Fit(int n);
  // Entry i made current for heading theta.
  void Take(int i, double theta) {
    uint64_t bits;
    std::memcpy(&bits, &theta, sizeof bits);
    Entry& e = entries_[i];
    if (e.bits == bits) return;
    e.bits = bits, e.c = std::cos(theta), e.s = std::sin(theta);
  }
  // Fit and every entry current for theta, in blocks on `threads` threads.
  void TakeAll(const std::vector<double>& theta, int threads);
  // After a resampling of a cloud of this cache's size: entry i is the old entry index[i].
  void Gather(const std::vector<int>& index);
  int size() const { return static_cast<int>(entries_.size()); }
  double c(int i) const { return entries_[i].c; }
  double s(int i) const { return entries_[i].s; }

 private:
  struct Entry {
    uint64_t bits;  // of the heading it was taken of
    double c, s;
  };
  std::vector<Entry> entries_, scratch_;  // scratch: of Gather (one pass), no allocation once grown
};

class ParticleCloud {
 public:
  // Writes particle i's state (x, y, theta and, with velocity, vx, vy).
  using StateSampler = std::function<void(int i)>;

  // Throws std::invalid_argument when !options.IsValid(). `stream` names the RNG
  // stream (Rng(options.seed, stream)).
  ParticleCloud(const FilterOptions& options, bool velocity, const std::string& stream);

  // The cloud resized to initial_particles (particles when 0), every particle from
  // `sample`, uniform weights, augmented MCL's averages reset.
  void Initialize(const StateSampler& sample);
  // Seeding around pose hypotheses: with fraction >= 1 a fresh cloud (resized to
  // initial_size()); else each particle, with probability `fraction`. A seeded particle
  // goes to hypothesis k with probability weight_k / sum of weights (sample(i, h) writes
  // its state); then weights uniform and augmented MCL reset. Throws
  // std::invalid_argument for no hypothesis or weights that do not sum to more than 0.
  using HypothesisSampler = std::function<void(int i, const PoseHypothesis& h)>;
  void SeedAround(const std::vector<PoseHypothesis>& hypotheses, double fraction, const HypothesisSampler& sample);
  // Weights uniform and augmented MCL reset, the states as the caller left them.
  void ResetWeights();
  // n particles (new ones' states unspecified until the caller samples them), weights
  // uniform.
  void Resize(int n);
  // The size a full (re-)initialisation gives: max(particles, initial_particles).
  int initial_size() const { return std::max(options_.particles, options_.initial_particles); }
  // Augmented MCL keeps its short- and long-term averages per channel, one per kind of
  // measurement, since their likelihoods are on different scales (bearings against a
  // uniform bearing, laser beams per metre); the injection probability is the largest
  // channel's. One sensor: channel 0 only.
  static constexpr int kChannels = 2;
  // w_i *= exp(log_likelihood_i - max), then normalised (uniform when every weight
  // vanishes); mean_likelihood feeds augmented MCL's `channel` (0 <= channel < kChannels).
  void MultiplyWeights(const std::vector<double>& log_likelihood, double mean_likelihood, int channel = 0);
  // The same product in log space, for a filter that computes log w_i + log p_i in its
  // own (parallel) loop: w = normalised exp(log_weights) (max-shifted; uniform when all
  // are -inf); mean_likelihood feeds augmented MCL's `channel`.
  void SetLogWeights(const std::vector<double>& log_weights, double mean_likelihood, int channel = 0);
  // The resampling policy: a cloud larger than `particles` (the first update after
  // Initialize with initial_particles) keeps `particles` of them; otherwise systematic
  // when ESS < resample_ess_fraction * N, to N particles (with kld, to KldSize()), then
  // augmented MCL's injection of states from `random_state`. True when it resampled.
  bool ResampleIfNeeded(const StateSampler& random_state);
  // Systematic resampling to n particles whatever the ESS (a filter can take its first
  // measurement with many particles and keep n).
  void ResampleTo(int n);

  // The heaviest mode's weighted mean and covariance.
  // With kld: the size a resampling now keeps; else `particles`.
  int KldSize() const;
  PoseEstimate Estimate() const;
  // The mode reported last (kNeighbourhood: around `previous`; kClusters: the heaviest
  // cluster with a particle in or next to the cell of `previous`'s position) unless
  // another holds more than mode_switch_ratio times its weight.
  PoseEstimate EstimateNear(const PoseEstimate& previous) const;
  // The modes of at least min_mass, heaviest first (weight = mass, pose = mean).
  std::vector<PoseHypothesis> Modes(double min_mass) const;
  // The particles of the mode Estimate() reports (kNeighbourhood: within mode_radius_m
  // of the estimate).
  std::vector<int> HeaviestMode() const;

  double EffectiveSampleSize() const { return semloc::EffectiveSampleSize(w); }
  double InjectionProbability() const;
  int size() const { return static_cast<int>(x.size()); }
  bool has_velocity() const { return velocity_; }
  const FilterOptions& options() const { return options_; }
  Rng* rng() { return &rng_; }

  // The particles (structure of arrays; vx, vy empty without velocity). Filters write
  // states through these; only the cloud changes their size.
  std::vector<double> x, y, theta, vx, vy, w;

  // A filter's own further state per particle: `width` doubles a particle, a row per
  // particle, which resampling copies with the particle and resizing resizes (a new
  // row's values unspecified until the filter's sampler writes them). Returns the
  // block's index for block().
  int AddBlock(int width);
  double* block(int index, int i) { return &blocks_[static_cast<size_t>(index)].values[static_cast<size_t>(i) * blocks_[static_cast<size_t>(index)].width]; }
  const double* block(int index, int i) const { return &blocks_[static_cast<size_t>(index)].values[static_cast<size_t>(i) * blocks_[static_cast<size_t>(index)].width]; }
  // The headings' cos and sin (HeadingTrig), for the filters' stages and the estimate: a
  // cache, so a const cloud hands it out too.
  HeadingTrig* heading_trig() const { return &heading_trig_; }

 private:
  // The estimate takes each heading's cos and sin when one of its neighbourhoods first
  // holds it (an estimate grows several over the same particles), or all of them at once
  // on more than one thread (EstimateTrig).
  HeadingTrig* EstimateTrig() const;
  // kNeighbourhood. The weighted mean pose and mass of the particles within
  // mode_radius_m of (cx, cy).
  PoseEstimate Neighbourhood(double cx, double cy, double* mass, HeadingTrig* trig) const;
  // The heaviest mode's mean; *centre: the point its neighbourhood is around.
  PoseEstimate StrongestMode(double* best_mass, Eigen::Vector2d* centre, HeadingTrig* trig) const;
  // Weighted covariance of (x, y, theta) about `mean` of the particles within
  // mode_radius_m of centre (theta deviations wrapped to (-pi, pi]).
  Eigen::Matrix3d Covariance(const Eigen::Vector2d& centre, const PoseEstimate& mean) const;
  // `count` particles picked systematically by weight (midpoints of the weight CDF).
  std::vector<int> SystematicPicks(int count) const;
  // Neighbourhood() of each candidate particle that no earlier candidate's covers
  // (weight = its mass), in the candidates' order; *grown_around: those candidates.
  std::vector<PoseHypothesis> NeighbourhoodModes(const std::vector<int>& candidates, HeadingTrig* trig,
                                                 std::vector<int>* grown_around = nullptr) const;

  // The estimate's mode holds localized_mass and its position std is <= mode_radius_m.
  bool Localized(const PoseEstimate& e) const;
  // The weights the estimate uses: w, or, right after an injection, the resampled
  // particles' uniform weights with the injected ones at zero.
  const std::vector<double>& EstimateWeights() const { return injected_ ? weighed_w_ : w; }

  // kClusters.
  struct Clustering {
    std::vector<int> label;                // per particle: its cluster
    std::vector<PoseHypothesis> clusters;  // per cluster: weighted mean, weight = mass
    int heaviest = -1;                     // the first cluster of the largest mass
  };
  // The cell key of a position (x, y) and heading.
  std::array<int64_t, 3> CellOf(double px, double py, double ptheta) const;
  int64_t ThetaBins() const;  // theta cells around the circle
  Clustering Cluster() const;
  // Cluster k's mean and weighted covariance of (x, y, theta) (theta deviations wrapped
  // to (-pi, pi]).
  PoseEstimate ClusterEstimate(const Clustering& c, int k) const;

  FilterOptions options_;
  bool velocity_;
  Rng rng_;
  std::array<AugmentedMcl, kChannels> augmented_;
  // augmented_[channel], or std::invalid_argument for a channel out of range.
  AugmentedMcl& Channel(int channel);
  bool injected_ = false;           // the last resampling injected states no measurement has weighed
  std::vector<double> weighed_w_;   // then: EstimateWeights()
  mutable HeadingTrig heading_trig_;
  std::vector<int> resample_index_;             // scratch of resampling
  std::array<std::vector<double>, 5> scratch_;  // of resampling: no allocation once grown
  struct Block {
    size_t width = 0;
    std::vector<double> values, scratch;  // row-major, a row per particle
  };
  std::vector<Block> blocks_;
};

}  // namespace semloc
