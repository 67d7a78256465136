#include "localization/mcl/particle_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "core/angles.h"
#include "core/error.h"

namespace semloc {
namespace {

// FNV-1a over a cell's three keys.
struct CellHash {
  size_t operator()(const std::array<int64_t, 3>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (const int64_t v : k) h = (h ^ static_cast<uint64_t>(v)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};

}  // namespace

bool FilterOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "filter", constraint); };
  if (particles < 1) return fail("particles >= 1");
  if (initial_particles < 0) return fail("initial_particles >= 0");
  if (!(resample_ess_fraction >= 0) || !std::isfinite(resample_ess_fraction)) return fail("resample_ess_fraction >= 0");
  for (const double a : {odometry.alpha1, odometry.alpha2, odometry.alpha3, odometry.alpha4})
    if (!(a >= 0) || !std::isfinite(a)) return fail("odometry.alpha1..alpha4 >= 0");
  if (!(alpha_slow >= 0 && alpha_slow <= 1)) return fail("alpha_slow in [0, 1]");
  if (!(alpha_fast >= 0 && alpha_fast <= 1)) return fail("alpha_fast in [0, 1]");
  if (alpha_fast > 0 && !(alpha_fast > alpha_slow)) return fail("alpha_fast > alpha_slow (or alpha_fast = 0)");
  if (!(mode_radius_m > 0) || !std::isfinite(mode_radius_m)) return fail("mode_radius_m > 0");
  if (!(cluster_cell_xy_m > 0) || !std::isfinite(cluster_cell_xy_m)) return fail("cluster_cell_xy_m > 0");
  if (!(cluster_cell_theta_rad > 0) || !(cluster_cell_theta_rad <= kTwoPi)) {
    return fail("cluster_cell_theta_rad in (0, 2 pi]");
  }
  if (!(mode_switch_ratio >= 1) || !std::isfinite(mode_switch_ratio)) return fail("mode_switch_ratio >= 1");
  if (!(localized_mass > 0 && localized_mass <= 1)) return fail("localized_mass in (0, 1]");
  if (threads < 1) return fail("threads >= 1");
  if (kld && !(kld_min_particles >= 1 && kld_min_particles <= particles)) {
    return fail("kld_min_particles in [1, particles]");
  }
  if (!(kld_epsilon > 0) || !std::isfinite(kld_epsilon)) return fail("kld_epsilon > 0");
  if (!std::isfinite(kld_z)) return fail("kld_z finite");
  return true;
}

int KldParticles(int k, double epsilon, double z) {
  if (k <= 1) return 0;
  const double b = 2.0 / (9.0 * (k - 1));
  const double x = 1 - b + std::sqrt(b) * z;
  const double n = std::ceil((k - 1) / (2 * epsilon) * x * x * x);
  return n >= 1e9 ? 1000000000 : static_cast<int>(n);
}

ParticleCloud::ParticleCloud(const FilterOptions& options, bool velocity, const std::string& stream)
    : options_(CheckedOptions(options)),
      velocity_(velocity),
      rng_(options.seed, stream),
      augmented_{AugmentedMcl(options.alpha_slow, options.alpha_fast), AugmentedMcl(options.alpha_slow, options.alpha_fast)} {
  Resize(options.particles);
}

AugmentedMcl& ParticleCloud::Channel(int channel) {
  if (channel < 0 || channel >= kChannels) throw std::invalid_argument("ParticleCloud: no augmented-MCL channel " + std::to_string(channel));
  return augmented_[static_cast<size_t>(channel)];
}

double ParticleCloud::InjectionProbability() const {
  double p = 0;
  for (const AugmentedMcl& a : augmented_) p = std::max(p, a.InjectionProbability());
  return p;
}

void ParticleCloud::Resize(int n) {
  injected_ = false;
  x.resize(n), y.resize(n), theta.resize(n), w.assign(n, 1.0 / n);
  if (velocity_) vx.resize(n), vy.resize(n);
  for (Block& b : blocks_) b.values.resize(static_cast<size_t>(n) * b.width);
}

int ParticleCloud::AddBlock(int width) {
  if (width < 1) throw std::invalid_argument("ParticleCloud::AddBlock: expected width >= 1");
  blocks_.push_back({static_cast<size_t>(width), std::vector<double>(static_cast<size_t>(size()) * width), {}});
  return static_cast<int>(blocks_.size()) - 1;
}

void ParticleCloud::SeedAround(const std::vector<PoseHypothesis>& hypotheses, double fraction,
                               const HypothesisSampler& sample) {
  if (hypotheses.empty()) throw std::invalid_argument("ParticleCloud::SeedAround: no hypothesis");
  std::vector<double> cdf;
  double total = 0;
  for (const PoseHypothesis& h : hypotheses) cdf.push_back(total += std::max(0.0, h.weight));
  if (!(total > 0)) throw std::invalid_argument("ParticleCloud::SeedAround: weights sum to zero");
  if (fraction >= 1) Resize(initial_size());  // every particle: a fresh cloud
  for (int i = 0; i < size(); ++i) {
    if (fraction < 1 && !(rng_.Uniform() < fraction)) continue;  // this particle stays
    size_t k = 0;
    if (hypotheses.size() > 1) {
      const double u = rng_.Uniform() * total;
      k = std::min(hypotheses.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
    }
    sample(i, hypotheses[k]);
  }
  ResetWeights();
}

void ParticleCloud::ResetWeights() {
  injected_ = false;
  std::fill(w.begin(), w.end(), 1.0 / size());
  for (AugmentedMcl& a : augmented_) a.Reset();
}

void ParticleCloud::Initialize(const StateSampler& sample) {
  Resize(std::max(options_.particles, options_.initial_particles));
  for (int i = 0; i < size(); ++i) sample(i);
  ResetWeights();
}

void ParticleCloud::MultiplyWeights(const std::vector<double>& lw, double mean_likelihood, int channel) {
  AugmentedMcl& augmented = Channel(channel);
  injected_ = false;
  const int n = size();
  double max_lw = -INFINITY;
  for (int i = 0; i < n; ++i) max_lw = std::max(max_lw, lw[i]);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    w[i] *= std::exp(lw[i] - max_lw);
    total += w[i];
  }
  if (!(total > 0) || !std::isfinite(total)) {
    std::fill(w.begin(), w.end(), 1.0 / n);
  } else {
    for (double& v : w) v /= total;
  }
  augmented.Observe(mean_likelihood);
}

void ParticleCloud::SetLogWeights(const std::vector<double>& log_weights, double mean_likelihood, int channel) {
  AugmentedMcl& augmented = Channel(channel);
  injected_ = false;
  augmented.Observe(mean_likelihood);
  NormalizeFromLog(log_weights, &w, options_.threads);
}

bool ParticleCloud::ResampleIfNeeded(const StateSampler& random_state) {
  if (size() > options_.particles) {
    ResampleTo(options_.particles);
    return true;
  }
  if (EffectiveSampleSize() >= options_.resample_ess_fraction * size()) return false;
  const double inject =
      options_.inject_only_when_lost && Estimate().localized ? 0.0 : InjectionProbability();
  ResampleTo(options_.kld ? KldSize() : size());
  if (!(inject > 0)) return true;
  // The estimate's weights: the resampled particles', without the injected ones (all of
  // them when every particle was replaced).
  weighed_w_.assign(size(), 0.0);
  int kept = 0;
  for (int i = 0; i < size(); ++i) {
    if (rng_.Uniform() < inject) {
      random_state(i);
    } else {
      weighed_w_[i] = 1, ++kept;
    }
  }
  injected_ = kept > 0 && kept < size();
  if (injected_)
    for (double& v : weighed_w_) v /= kept;
  return true;
}

int ParticleCloud::KldSize() const {
  if (!options_.kld) return options_.particles;
  // The cells a systematic resample of `particles` would occupy.
  std::vector<int> picks;
  Rng rng = rng_;  // a copy: sizing draws nothing from the cloud's stream
  SystematicResample(w, &rng, &picks, options_.particles);
  std::unordered_set<std::array<int64_t, 3>, CellHash> cells;
  cells.reserve(picks.size());
  for (const int i : picks) cells.insert(CellOf(x[i], y[i], theta[i]));
  const int n = KldParticles(static_cast<int>(cells.size()), options_.kld_epsilon, options_.kld_z);
  return std::clamp(n, options_.kld_min_particles, options_.particles);
}

void ParticleCloud::ResampleTo(int n) {
  if (n < 1) throw std::invalid_argument("ParticleCloud::ResampleTo: expected n >= 1");
  SystematicResample(w, &rng_, &resample_index_, n);
  // Into the scratch columns, then swapped (no allocation once they have grown); one
  // pass over the indices for all columns.
  std::vector<double>&sx = scratch_[0], &sy = scratch_[1], &st = scratch_[2], &svx = scratch_[3], &svy = scratch_[4];
  sx.resize(n), sy.resize(n), st.resize(n);
  if (velocity_) {
    svx.resize(n), svy.resize(n);
    for (int i = 0; i < n; ++i) {
      const int j = resample_index_[i];
      sx[i] = x[j], sy[i] = y[j], st[i] = theta[j], svx[i] = vx[j], svy[i] = vy[j];
    }
    vx.swap(svx), vy.swap(svy);
  } else {
    for (int i = 0; i < n; ++i) {
      const int j = resample_index_[i];
      sx[i] = x[j], sy[i] = y[j], st[i] = theta[j];
    }
  }
  x.swap(sx), y.swap(sy), theta.swap(st);
  if (heading_trig_.size() == static_cast<int>(w.size())) heading_trig_.Gather(resample_index_);
  for (Block& b : blocks_) {
    b.scratch.resize(static_cast<size_t>(n) * b.width);
    for (int i = 0; i < n; ++i)
      std::copy_n(&b.values[static_cast<size_t>(resample_index_[i]) * b.width], b.width, &b.scratch[static_cast<size_t>(i) * b.width]);
    b.values.swap(b.scratch);
  }
  w.assign(n, 1.0 / n);
  injected_ = false;
}

std::array<int64_t, 3> ParticleCloud::CellOf(double px, double py, double ptheta) const {
  // Clamped so that a far-away (or non-finite) state cannot overflow a key.
  auto key = [](double v, double cell) {
    const double k = std::floor(v / cell);
    return static_cast<int64_t>(std::isfinite(k) ? std::clamp(k, -1e15, 1e15) : 0.0);
  };
  const int64_t bins = ThetaBins();
  const double t = WrapAngle(ptheta) + kPi;  // [0, 2 pi]
  return {key(px, options_.cluster_cell_xy_m), key(py, options_.cluster_cell_xy_m),
          std::min<int64_t>(bins - 1, std::max<int64_t>(0, key(t, kTwoPi / bins)))};
}

int64_t ParticleCloud::ThetaBins() const {
  return std::max<int64_t>(1, std::llround(kTwoPi / options_.cluster_cell_theta_rad));
}

ParticleCloud::Clustering ParticleCloud::Cluster() const {
  const std::vector<double>& ew = EstimateWeights();
  // AMCL's pf_kdtree_cluster on a hash of the occupied cells: cells are numbered in the
  // order their first particle appears, joined with every occupied neighbour (keys within
  // 1; theta modulo its bins) by union-find, and clusters numbered in the order of their
  // first cell. Deterministic for a given cloud.
  const int n = size();
  const int64_t bins = ThetaBins();
  std::unordered_map<std::array<int64_t, 3>, int, CellHash> cell_index;
  cell_index.reserve(static_cast<size_t>(n));
  std::vector<std::array<int64_t, 3>> cells;
  std::vector<int> cell_of(n);
  for (int i = 0; i < n; ++i) {
    const auto key = CellOf(x[i], y[i], theta[i]);
    const auto [it, inserted] = cell_index.try_emplace(key, static_cast<int>(cells.size()));
    if (inserted) cells.push_back(key);
    cell_of[i] = it->second;
  }
  std::vector<int> parent(cells.size());
  for (size_t c = 0; c < cells.size(); ++c) parent[c] = static_cast<int>(c);
  auto find = [&](int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  for (size_t c = 0; c < cells.size(); ++c) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dt = -1; dt <= 1; ++dt) {
          if (dx == 0 && dy == 0 && dt == 0) continue;
          const std::array<int64_t, 3> k = {cells[c][0] + dx, cells[c][1] + dy, ((cells[c][2] + dt) % bins + bins) % bins};
          const auto it = cell_index.find(k);
          if (it == cell_index.end()) continue;
          const int a = find(static_cast<int>(c)), b = find(it->second);
          if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
  }
  Clustering result;
  std::vector<int> cluster_of_root(cells.size(), -1);
  std::vector<std::array<double, 5>> sums;  // mass, x, y, cos, sin
  result.label.resize(n);
  for (int i = 0; i < n; ++i) {
    const int root = find(cell_of[i]);
    if (cluster_of_root[root] < 0) {
      cluster_of_root[root] = static_cast<int>(sums.size());
      sums.push_back({0, 0, 0, 0, 0});
    }
    const int k = result.label[i] = cluster_of_root[root];
    std::array<double, 5>& s = sums[k];
    s[0] += ew[i], s[1] += ew[i] * x[i], s[2] += ew[i] * y[i];
    const double th = theta[i];  // read once, so that cos and sin become one sincos (s may alias theta)
    s[3] += ew[i] * std::cos(th), s[4] += ew[i] * std::sin(th);
  }
  double best = -1;
  for (size_t k = 0; k < sums.size(); ++k) {
    const auto& s = sums[k];
    PoseHypothesis h;
    h.weight = s[0];
    if (s[0] > 0) h.x = s[1] / s[0], h.y = s[2] / s[0];
    h.theta = s[3] == 0 && s[4] == 0 ? 0.0 : std::atan2(s[4], s[3]);
    result.clusters.push_back(h);
    if (s[0] > best) best = s[0], result.heaviest = static_cast<int>(k);
  }
  return result;
}

PoseEstimate ParticleCloud::ClusterEstimate(const Clustering& c, int k) const {
  const std::vector<double>& ew = EstimateWeights();
  PoseEstimate e;
  e.position_spread_m = PositionSpread(x, y, ew);
  if (k < 0) return e;
  const PoseHypothesis& h = c.clusters[k];
  e.x = h.x, e.y = h.y, e.theta = h.theta;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < size(); ++i) {
    if (c.label[i] != k) continue;
    const Eigen::Vector3d d(x[i] - e.x, y[i] - e.y, AngleDiff(theta[i], e.theta));
    cov += ew[i] * d * d.transpose();
  }
  if (h.weight > 0) cov /= h.weight;
  e.covariance = 0.5 * (cov + cov.transpose());  // exactly symmetric (the sums' rounding is not)
  e.mode_mass = h.weight;
  e.localized = Localized(e);
  return e;
}

void HeadingTrig::Fit(int n) {
  if (size() == n) return;
  // Empty: the bits of a NaN, with that NaN's own cos and sin (a heading of those very
  // bits finds them right).
  const double empty = std::numeric_limits<double>::quiet_NaN();
  Entry e{0, std::cos(empty), std::sin(empty)};
  std::memcpy(&e.bits, &empty, sizeof e.bits);
  entries_.resize(n, e);
}

void HeadingTrig::TakeAll(const std::vector<double>& theta, int threads) {
  Fit(static_cast<int>(theta.size()));
  ParallelBlocks(size(), threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) Take(i, theta[i]);
  });
}

void HeadingTrig::Gather(const std::vector<int>& index) {
  const int n = static_cast<int>(index.size());
  scratch_.resize(n);
  for (int i = 0; i < n; ++i) scratch_[i] = entries_[index[i]];
  entries_.swap(scratch_);
}

HeadingTrig* ParticleCloud::EstimateTrig() const {
  if (options_.threads > 1) {
    heading_trig_.TakeAll(theta, options_.threads);
  } else {
    heading_trig_.Fit(size());
  }
  return &heading_trig_;
}

PoseEstimate ParticleCloud::Neighbourhood(double cx, double cy, double* mass, HeadingTrig* trig) const {
  const std::vector<double>& ew = EstimateWeights();
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  double m = 0, sx = 0, sy = 0, sc = 0, ss = 0;
  for (int i = 0; i < size(); ++i) {
    const double dx = x[i] - cx, dy = y[i] - cy;
    if (dx * dx + dy * dy > r2) continue;
    trig->Take(i, theta[i]);
    m += ew[i];
    sx += ew[i] * x[i], sy += ew[i] * y[i];
    sc += ew[i] * trig->c(i), ss += ew[i] * trig->s(i);
  }
  *mass = m;
  PoseEstimate e;
  if (m > 0) {
    e.x = sx / m;
    e.y = sy / m;
    e.theta = sc == 0 && ss == 0 ? 0.0 : std::atan2(ss, sc);
  }
  return e;
}

std::vector<int> ParticleCloud::SystematicPicks(int count) const {
  const std::vector<double>& ew = EstimateWeights();
  std::vector<int> picks;
  double cumulative = 0;
  int i = 0;
  for (int c = 0; c < count && size() > 0; ++c) {
    const double u = (c + 0.5) / count;
    while (i < size() - 1 && cumulative + ew[i] < u) cumulative += ew[i++];
    picks.push_back(i);
  }
  return picks;
}

std::vector<PoseHypothesis> ParticleCloud::NeighbourhoodModes(const std::vector<int>& candidates, HeadingTrig* trig,
                                                               std::vector<int>* grown_around) const {
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  std::vector<PoseHypothesis> clusters;
  std::vector<int> local;
  std::vector<int>& centres = grown_around ? *grown_around : local;  // the particles the clusters were grown around
  centres.clear();
  for (const int i : candidates) {
    const bool known = std::any_of(centres.begin(), centres.end(), [&](int j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j];
      return dx * dx + dy * dy <= r2;
    });
    if (known) continue;
    centres.push_back(i);
    double mass;
    const PoseEstimate e = Neighbourhood(x[i], y[i], &mass, trig);
    clusters.push_back({e.x, e.y, e.theta, mass});
  }
  return clusters;
}

PoseEstimate ParticleCloud::StrongestMode(double* best_mass, Eigen::Vector2d* centre, HeadingTrig* trig) const {
  const std::vector<double>& ew = EstimateWeights();
  // Neighbourhoods around the heaviest few particles and around particles picked
  // systematically by weight (a mode of mass m gets about 16 m of those picks); the
  // estimate is the heaviest. The heaviest particles alone can all sit in a light mode
  // that fits a little better than a heavy one.
  const int n = size();
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  const int heaviest = std::min(n, 8);
  std::partial_sort(order.begin(), order.begin() + heaviest, order.end(), [&](int a, int b) { return ew[a] > ew[b]; });
  order.resize(heaviest);
  for (const int i : SystematicPicks(16)) order.push_back(i);
  *best_mass = 0;
  PoseEstimate best;
  std::vector<int> centres;
  const std::vector<PoseHypothesis> clusters = NeighbourhoodModes(order, trig, &centres);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const PoseHypothesis& c = clusters[k];
    if (c.weight <= *best_mass) continue;
    *best_mass = c.weight;
    best.x = c.x, best.y = c.y, best.theta = c.theta;
    if (centre) *centre = Eigen::Vector2d(x[centres[k]], y[centres[k]]);
  }
  return best;
}

Eigen::Matrix3d ParticleCloud::Covariance(const Eigen::Vector2d& centre, const PoseEstimate& mean) const {
  const std::vector<double>& ew = EstimateWeights();
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  // c += (ew d) d^T written out, entry by entry in the same operations as Eigen's outer
  // product: (ew d_r) d_c (so c is not quite symmetric until the end).
  double c[3][3] = {};
  double m = 0;
  for (int i = 0; i < size(); ++i) {
    const double dx = x[i] - centre.x(), dy = y[i] - centre.y();
    if (dx * dx + dy * dy > r2) continue;
    const double d[3] = {x[i] - mean.x, y[i] - mean.y, AngleDiff(theta[i], mean.theta)};
    for (int r = 0; r < 3; ++r) {
      const double wd = ew[i] * d[r];
      for (int k = 0; k < 3; ++k) c[r][k] += wd * d[k];
    }
    m += ew[i];
  }
  Eigen::Matrix3d cov;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) cov(r, k) = c[r][k];
  if (m > 0) cov /= m;
  return 0.5 * (cov + cov.transpose());  // exactly symmetric (the sums' rounding is not)
}

std::vector<PoseHypothesis> ParticleCloud::Modes(double min_mass) const {
  std::vector<PoseHypothesis> modes;
  // ~64 m picks in a mode of mass m
  const std::vector<PoseHypothesis> all =
      options_.estimator == ModeEstimator::kNeighbourhood
          ? NeighbourhoodModes(SystematicPicks(64), EstimateTrig())
          : Cluster().clusters;
  for (const PoseHypothesis& c : all)
    if (c.weight >= min_mass) modes.push_back(c);
  std::stable_sort(modes.begin(), modes.end(),
                   [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.weight > b.weight; });
  return modes;
}

std::vector<int> ParticleCloud::HeaviestMode() const {
  std::vector<int> members;
  if (options_.estimator == ModeEstimator::kNeighbourhood) {
    const PoseEstimate e = Estimate();
    const double r2 = options_.mode_radius_m * options_.mode_radius_m;
    for (int i = 0; i < size(); ++i) {
      const double dx = x[i] - e.x, dy = y[i] - e.y;
      if (dx * dx + dy * dy <= r2) members.push_back(i);
    }
    return members;
  }
  const Clustering c = Cluster();
  for (int i = 0; i < size(); ++i)
    if (c.label[i] == c.heaviest) members.push_back(i);
  return members;
}

PoseEstimate ParticleCloud::Estimate() const {
  const std::vector<double>& ew = EstimateWeights();
  if (options_.estimator == ModeEstimator::kNeighbourhood) {
    double mass;
    Eigen::Vector2d centre;
    PoseEstimate best = StrongestMode(&mass, &centre, EstimateTrig());
    best.covariance = Covariance(centre, best);
    best.mode_mass = mass;
    best.position_spread_m = PositionSpread(x, y, ew);
    best.localized = Localized(best);
    return best;
  }
  const Clustering c = Cluster();
  return ClusterEstimate(c, c.heaviest);
}

bool ParticleCloud::Localized(const PoseEstimate& e) const {
  return e.mode_mass >= options_.localized_mass &&
         std::sqrt(e.covariance(0, 0) + e.covariance(1, 1)) <= options_.mode_radius_m;
}

PoseEstimate ParticleCloud::EstimateNear(const PoseEstimate& previous) const {
  const std::vector<double>& ew = EstimateWeights();
  if (options_.estimator == ModeEstimator::kNeighbourhood) {
    double best_mass;
    Eigen::Vector2d centre;
    HeadingTrig* trig = EstimateTrig();
    PoseEstimate e = StrongestMode(&best_mass, &centre, trig);
    double mass = best_mass;
    if (options_.mode_switch_ratio > 1) {
      double near_mass;
      const PoseEstimate near = Neighbourhood(previous.x, previous.y, &near_mass, trig);
      if (near_mass > 0 && best_mass <= options_.mode_switch_ratio * near_mass) {
        e = near;
        centre = Eigen::Vector2d(previous.x, previous.y);
        mass = near_mass;
      }
    }
    e.covariance = Covariance(centre, e);
    e.mode_mass = mass;
    e.localized = Localized(e);
    e.position_spread_m = PositionSpread(x, y, ew);
    return e;
  }
  const Clustering c = Cluster();
  int k = c.heaviest;
  if (options_.mode_switch_ratio > 1 && k >= 0) {
    // The heaviest cluster with a particle in or next to the previous position's cell.
    const auto at = CellOf(previous.x, previous.y, 0);
    int near = -1;
    for (int i = 0; i < size(); ++i) {
      const int label = c.label[i];
      if (near >= 0 && c.clusters[label].weight <= c.clusters[near].weight) continue;
      const double kx = std::floor(x[i] / options_.cluster_cell_xy_m), ky = std::floor(y[i] / options_.cluster_cell_xy_m);
      if (std::abs(kx - static_cast<double>(at[0])) <= 1 && std::abs(ky - static_cast<double>(at[1])) <= 1) near = label;
    }
    if (near >= 0 && c.clusters[k].weight <= options_.mode_switch_ratio * c.clusters[near].weight) k = near;
  }
  return ClusterEstimate(c, k);
}

}  // namespace semloc
