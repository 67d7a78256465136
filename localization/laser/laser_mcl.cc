#include "localization/laser/laser_mcl.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "localization/core/angles.h"

namespace semloc {

LikelihoodField::LikelihoodField(const OccupancyGrid& grid, const LikelihoodFieldOptions& o)
    : frame_(grid), width_(grid.width), height_(grid.height), inv_resolution_(static_cast<float>(1 / grid.resolution_m)) {
  frame_.cells.clear();
  // distanceTransform measures to the nearest zero pixel: occupied cells are the zeros.
  cv::Mat src(height_, width_, CV_8U);
  for (int cy = 0; cy < height_; ++cy)
    for (int cx = 0; cx < width_; ++cx) src.at<uint8_t>(cy, cx) = grid.at(cx, cy) == OccupancyGrid::kOccupied ? 0 : 255;
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const double uniform = o.z_rand / o.range_max_m;
  const double norm = 1.0 / (std::sqrt(2 * kPi) * o.sigma_hit_m);
  distance_.resize(static_cast<size_t>(width_) * height_);
  log_p_.resize(distance_.size());
  for (int cy = 0; cy < height_; ++cy) {
    for (int cx = 0; cx < width_; ++cx) {
      const size_t i = static_cast<size_t>(cy) * width_ + cx;
      const double d = dist.at<float>(cy, cx) * grid.resolution_m;
      distance_[i] = static_cast<float>(d);
      log_p_[i] = static_cast<float>(
          std::log(o.z_hit * norm * std::exp(-d * d / (2 * o.sigma_hit_m * o.sigma_hit_m)) + uniform));
    }
  }
  log_p_outside_ = static_cast<float>(std::log(uniform));
}

double LikelihoodField::LogLikelihood(double x, double y, double theta, const float* ex, const float* ey,
                                      int n) const {
  const Eigen::Vector2d g = frame_.ToGrid(x, y);
  const double th = theta - frame_.origin_yaw;
  // In cell units: endpoint cell = (p + R e) / resolution.
  const float px = static_cast<float>(g.x()) * inv_resolution_, py = static_cast<float>(g.y()) * inv_resolution_;
  const float c = static_cast<float>(std::cos(th)) * inv_resolution_, s = static_cast<float>(std::sin(th)) * inv_resolution_;
  const float w = static_cast<float>(width_), h = static_cast<float>(height_);
  float sum = 0;
  for (int k = 0; k < n; ++k) {
    const float cx = px + c * ex[k] - s * ey[k];
    const float cy = py + s * ex[k] + c * ey[k];
    if (cx >= 0 && cy >= 0 && cx < w && cy < h) {
      sum += log_p_[static_cast<size_t>(static_cast<int>(cy)) * width_ + static_cast<int>(cx)];
    } else {
      sum += log_p_outside_;
    }
  }
  return sum;
}

LaserMcl::LaserMcl(const OccupancyGrid& grid, const LaserMclOptions& options)
    : grid_(grid),
      options_(options),
      field_(grid, options.field),
      rng_(options.seed, "laser_mcl"),
      augmented_(options.alpha_slow, options.alpha_fast) {
  for (int i = 0; i < grid.width * grid.height; ++i)
    if (grid.cells[i] == OccupancyGrid::kFree) free_cells_.push_back(i);
  const int n = options.particles;
  x_.resize(n), y_.resize(n), theta_.resize(n), w_.assign(n, 1.0 / n), log_w_.resize(n);
  components_ = {{0, n, 0.0}};
}

void LaserMcl::SampleFree(int i) {
  if (free_cells_.empty()) {
    x_[i] = y_[i] = 0;
  } else {
    const int cell = free_cells_[rng_.UniformInt(static_cast<int>(free_cells_.size()))];
    const Eigen::Vector2d c = grid_.CellCentre(cell % grid_.width, cell / grid_.width);
    x_[i] = c.x() + rng_.Uniform(-0.5, 0.5) * grid_.resolution_m;
    y_[i] = c.y() + rng_.Uniform(-0.5, 0.5) * grid_.resolution_m;
  }
  theta_[i] = rng_.Uniform(-kPi, kPi);
}

void LaserMcl::InitializeUniform() {
  for (int i = 0; i < size(); ++i) SampleFree(i);
  std::fill(w_.begin(), w_.end(), 1.0 / size());
  components_ = {{0, size(), 0.0}};
  augmented_.Reset();
}

void LaserMcl::InitializeAround(double x, double y, double theta, double radius_m, double half_angle_rad,
                                double fraction) {
  InitializeAround({PoseHypothesis{x, y, theta, 1.0}}, radius_m, half_angle_rad, fraction);
}

void LaserMcl::SampleAround(const PoseHypothesis& h, double radius_m, double half_angle_rad, double* x, double* y,
                            double* theta) {
  // Uniform over the disc, preferring free cells (a few tries, then anywhere in it).
  for (int attempt = 0; attempt < 20; ++attempt) {
    const double r = radius_m * std::sqrt(rng_.Uniform()), a = rng_.Uniform(-kPi, kPi);
    *x = h.x + r * std::cos(a);
    *y = h.y + r * std::sin(a);
    int cx, cy;
    if (grid_.CellOf(*x, *y, &cx, &cy) && grid_.at(cx, cy) == OccupancyGrid::kFree) break;
  }
  *theta = WrapAngle(h.theta + rng_.Uniform(-half_angle_rad, half_angle_rad));
}

void LaserMcl::InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m,
                                double half_angle_rad, double fraction) {
  if (hypotheses.empty()) throw std::invalid_argument("LaserMcl::InitializeAround: no hypothesis");
  std::vector<double> cdf;
  double total = 0;
  for (const PoseHypothesis& h : hypotheses) cdf.push_back(total += std::max(0.0, h.weight));
  if (!(total > 0)) throw std::invalid_argument("LaserMcl::InitializeAround: weights sum to zero");
  if (options_.mixture.enabled && (hypotheses.size() > 1 || fraction < 1)) {
    InitializeMixture(hypotheses, radius_m, half_angle_rad, fraction);
    return;
  }
  for (int i = 0; i < size(); ++i) {
    if (fraction < 1 && !(rng_.Uniform() < fraction)) continue;  // this particle stays
    size_t k = 0;
    if (hypotheses.size() > 1) {
      const double u = rng_.Uniform() * total;
      k = std::min(hypotheses.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
    }
    SampleAround(hypotheses[k], radius_m, half_angle_rad, &x_[i], &y_[i], &theta_[i]);
  }
  std::fill(w_.begin(), w_.end(), 1.0 / size());
  components_ = {{0, size(), 0.0}};
  augmented_.Reset();
}

void LaserMcl::InitializeMixture(const std::vector<PoseHypothesis>& hypotheses, double radius_m,
                                 double half_angle_rad, double fraction) {
  const int n = size();
  const int kept = fraction < 1 ? static_cast<int>(std::lround(std::max(0.0, 1 - fraction) * n)) : 0;
  std::vector<int> counts;
  std::vector<double> log_weights;
  for (auto& a : scratch_) a.clear();
  if (kept > 0) {  // the cloud as it was, as one component
    ResampleComponent({0, n, 0.0}, kept);
    counts.push_back(kept);
    log_weights.push_back(std::log(1 - fraction));
  }
  std::vector<const PoseHypothesis*> seeded;
  double total = 0;
  for (const PoseHypothesis& h : hypotheses)
    if (h.weight > 0) seeded.push_back(&h), total += h.weight;
  const int moved = n - kept, k_count = static_cast<int>(seeded.size());
  for (int k = 0; k < k_count; ++k) {
    const int count = moved / k_count + (k < moved % k_count ? 1 : 0);
    if (count == 0) continue;
    for (int j = 0; j < count; ++j) {
      double x, y, th;
      SampleAround(*seeded[k], radius_m, half_angle_rad, &x, &y, &th);
      scratch_[0].push_back(x), scratch_[1].push_back(y), scratch_[2].push_back(th);
    }
    counts.push_back(count);
    log_weights.push_back(std::log(std::min(1.0, fraction) * seeded[k]->weight / total));
  }
  TakeScratch(counts, log_weights);
  augmented_.Reset();
}

void LaserMcl::ResampleComponent(const Component& c, int count) {
  std::vector<double>& v = scratch_[3];
  v.assign(w_.begin() + c.begin, w_.begin() + c.end);
  double sum = 0;
  for (double w : v) sum += w;
  for (double& w : v) w = sum > 0 ? w / sum : 1.0 / v.size();
  SystematicResample(v, &rng_, &resample_index_, count);
  for (int j : resample_index_) {
    scratch_[0].push_back(x_[c.begin + j]);
    scratch_[1].push_back(y_[c.begin + j]);
    scratch_[2].push_back(theta_[c.begin + j]);
  }
}

void LaserMcl::TakeScratch(const std::vector<int>& counts, const std::vector<double>& log_weights) {
  double max_lw = -INFINITY, z = 0;
  for (double l : log_weights) max_lw = std::max(max_lw, l);
  for (double l : log_weights) z += std::exp(l - max_lw);
  x_.swap(scratch_[0]), y_.swap(scratch_[1]), theta_.swap(scratch_[2]);
  const int n = static_cast<int>(x_.size());
  w_.resize(n), log_w_.resize(n);
  components_.clear();
  int begin = 0;
  for (size_t c = 0; c < counts.size(); ++c) {
    const double lw = log_weights[c] - max_lw - std::log(z);
    components_.push_back({begin, begin + counts[c], lw});
    for (int i = begin; i < begin + counts[c]; ++i) w_[i] = std::exp(lw) / counts[c];
    begin += counts[c];
  }
}

std::vector<double> LaserMcl::component_weights() const {
  std::vector<double> out;
  for (const Component& c : components_) out.push_back(std::exp(c.log_weight));
  return out;
}

void LaserMcl::PredictOdometry(const OdomSample& previous, const OdomSample& current) {
  SampleOdometryMotion(previous, current, options_.odometry, &rng_, &x_, &y_, &theta_);
}

namespace {

// Up to max_beams evenly spaced valid beams of the scan as endpoints in the robot frame;
// returns their count (0: no valid beam).
int ScanEndpoints(const LaserScan& scan, int max_beams, std::vector<int>* valid, std::vector<float>* ex,
                  std::vector<float>* ey) {
  valid->clear();
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const float r = scan.ranges[k];
    if (std::isfinite(r) && r >= scan.range_min && r < scan.range_max) valid->push_back(static_cast<int>(k));
  }
  if (valid->empty()) return 0;
  const int n = std::min<int>(max_beams, static_cast<int>(valid->size()));
  ex->resize(n);
  ey->resize(n);
  for (int j = 0; j < n; ++j) {
    const int k = (*valid)[static_cast<size_t>(j) * valid->size() / n];
    const double a = scan.angle_min + k * scan.angle_increment;
    (*ex)[j] = static_cast<float>(scan.ranges[k] * std::cos(a));
    (*ey)[j] = static_cast<float>(scan.ranges[k] * std::sin(a));
  }
  return n;
}

}  // namespace

double LaserMcl::ScanLogLikelihood(const LaserScan& scan, double x, double y, double theta) const {
  std::vector<int> valid;
  std::vector<float> ex, ey;
  const int n = ScanEndpoints(scan, options_.max_beams, &valid, &ex, &ey);
  if (n == 0) return NAN;
  return std::min(1.0, options_.independent_beams / n) * field_.LogLikelihood(x, y, theta, ex.data(), ey.data(), n);
}

bool LaserMcl::Update(const LaserScan& scan) {
  const int n = ScanEndpoints(scan, options_.max_beams, &valid_beams_, &ex_, &ey_);  // reused: no allocation
  if (n == 0) return false;
  const double scale = std::min(1.0, options_.independent_beams / n);
  mean_terms_.resize(size());
  ParallelBlocks(size(), options_.threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const double ll = field_.LogLikelihood(x_[i], y_[i], theta_[i], ex_.data(), ey_.data(), n);
      mean_terms_[i] = w_[i] * std::exp(ll / n);
      log_w_[i] = std::log(w_[i]) + scale * ll;
    }
  });
  double mean_like = 0;  // summed in particle order: the same for any thread count
  for (int i = 0; i < size(); ++i) mean_like += mean_terms_[i];
  mean_beam_likelihood_ = mean_like;
  augmented_.Observe(mean_like);
  if (components_.size() > 1) {
    UpdateMixtureWeights();
    MergeComponents();
    PruneComponents();
  } else {
    NormalizeFromLog(log_w_, &w_, options_.threads);
  }
  return true;
}

void LaserMcl::UpdateMixtureWeights() {
  // L_c = log sum of the component's log_w (its weight times its scan likelihood);
  // new log weight = forgetting * old + (L_c - old), normalised over components.
  const size_t k_count = components_.size();
  std::vector<double> log_sum(k_count), score(k_count);
  double max_score = -INFINITY;
  for (size_t c = 0; c < k_count; ++c) {
    const Component& comp = components_[c];
    double m = -INFINITY, z = 0;
    for (int i = comp.begin; i < comp.end; ++i) m = std::max(m, log_w_[i]);
    if (std::isfinite(m))
      for (int i = comp.begin; i < comp.end; ++i) z += std::exp(log_w_[i] - m);
    log_sum[c] = std::isfinite(m) ? m + std::log(z) : -INFINITY;
    score[c] = std::isfinite(m) ? options_.mixture.forgetting * comp.log_weight + (log_sum[c] - comp.log_weight)
                                : -INFINITY;
    max_score = std::max(max_score, score[c]);
  }
  if (!std::isfinite(max_score)) {  // no particle can explain the scan: keep the weights
    for (const Component& comp : components_)
      for (int i = comp.begin; i < comp.end; ++i) w_[i] = std::exp(comp.log_weight) / (comp.end - comp.begin);
    return;
  }
  double z = 0;
  for (double v : score) z += std::exp(v - max_score);
  for (size_t c = 0; c < k_count; ++c) {
    Component& comp = components_[c];
    comp.log_weight = std::max(-700.0, score[c] - max_score - std::log(z));  // never exactly 0
    for (int i = comp.begin; i < comp.end; ++i)
      w_[i] = std::isfinite(log_sum[c]) ? std::exp(log_w_[i] - log_sum[c] + comp.log_weight) : 0.0;
  }
}

void LaserMcl::MergeComponents() {
  const MixtureOptions& mo = options_.mixture;
  const size_t k_count = components_.size();
  std::vector<PoseEstimate> mean(k_count);
  for (size_t c = 0; c < k_count; ++c) {
    const Component& comp = components_[c];
    std::vector<double>& v = scratch_[3];
    v.assign(w_.begin() + comp.begin, w_.begin() + comp.end);
    double sum = 0;
    for (double w : v) sum += w;
    for (double& w : v) w = sum > 0 ? w / sum : 1.0 / v.size();
    mean[c] = WeightedPose(std::vector<double>(x_.begin() + comp.begin, x_.begin() + comp.end),
                           std::vector<double>(y_.begin() + comp.begin, y_.begin() + comp.end),
                           std::vector<double>(theta_.begin() + comp.begin, theta_.begin() + comp.end), v);
  }
  // Strongest first; a compact component joins the first compact, stronger one it lies close to.
  std::vector<size_t> order(k_count);
  for (size_t c = 0; c < k_count; ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return components_[a].log_weight > components_[b].log_weight; });
  std::vector<size_t> target(k_count);
  for (size_t c = 0; c < k_count; ++c) target[c] = c;
  bool merged = false;
  auto compact = [&](size_t c) { return mean[c].position_spread_m < mo.merge_radius_m; };
  for (size_t a = 0; a < k_count; ++a) {
    const size_t c = order[a];
    if (!compact(c)) continue;
    for (size_t b = 0; b < a; ++b) {
      const size_t t = order[b];
      if (target[t] != t || !compact(t)) continue;
      if (std::hypot(mean[c].x - mean[t].x, mean[c].y - mean[t].y) < mo.merge_radius_m &&
          std::abs(AngleDiff(mean[c].theta, mean[t].theta)) < mo.merge_angle_rad) {
        target[c] = t;
        merged = true;
        break;
      }
    }
  }
  if (!merged) return;
  // Rebuild the arrays: each surviving component followed by those merged into it. The
  // particles keep their weights; a merged component's weight is the sum of its parts'.
  for (auto& a : scratch_) a.clear();
  std::vector<Component> rebuilt;
  for (size_t t = 0; t < k_count; ++t) {
    if (target[t] != t) continue;
    Component out{static_cast<int>(scratch_[0].size()), 0, -INFINITY};
    double weight = 0;
    for (size_t c = 0; c < k_count; ++c) {
      if (target[c] != t) continue;
      const Component& comp = components_[c];
      weight += std::exp(comp.log_weight);
      for (int i = comp.begin; i < comp.end; ++i) {
        scratch_[0].push_back(x_[i]), scratch_[1].push_back(y_[i]), scratch_[2].push_back(theta_[i]);
        scratch_[3].push_back(w_[i]);
      }
    }
    out.end = static_cast<int>(scratch_[0].size());
    out.log_weight = std::log(weight);
    rebuilt.push_back(out);
  }
  x_.swap(scratch_[0]), y_.swap(scratch_[1]), theta_.swap(scratch_[2]), w_.swap(scratch_[3]);
  components_ = std::move(rebuilt);
}

void LaserMcl::PruneComponents() {
  double kept_weight = 0;
  int freed = 0;
  for (const Component& c : components_) {
    if (std::exp(c.log_weight) < options_.mixture.prune_weight) {
      freed += c.end - c.begin;
    } else {
      kept_weight += std::exp(c.log_weight);
    }
  }
  if (freed == 0 || !(kept_weight > 0)) return;
  // The survivors share the freed particles by weight (largest remainders) and are
  // resampled to their new sizes.
  std::vector<const Component*> kept;
  std::vector<int> counts;
  std::vector<double> log_weights, remainder;
  int given = 0;
  for (const Component& c : components_) {
    if (std::exp(c.log_weight) < options_.mixture.prune_weight) continue;
    const double share = freed * std::exp(c.log_weight) / kept_weight;
    kept.push_back(&c);
    counts.push_back(c.end - c.begin + static_cast<int>(share));
    remainder.push_back(share - static_cast<int>(share));
    log_weights.push_back(c.log_weight);
    given += static_cast<int>(share);
  }
  std::vector<size_t> order(kept.size());
  for (size_t c = 0; c < order.size(); ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return remainder[a] > remainder[b]; });
  for (size_t j = 0; given < freed; ++j, ++given) ++counts[order[j % order.size()]];
  for (auto& a : scratch_) a.clear();
  for (size_t c = 0; c < kept.size(); ++c) ResampleComponent(*kept[c], counts[c]);
  TakeScratch(counts, log_weights);
}

bool LaserMcl::ResampleIfNeeded() {
  const double inject = augmented_.InjectionProbability();
  if (components_.size() > 1) {
    // Each component among its own particles, when its own weights have degenerated.
    bool resampled = false;
    for (const Component& c : components_) {
      const int count = c.end - c.begin;
      double sum = 0, sum2 = 0;
      for (int i = c.begin; i < c.end; ++i) sum += w_[i], sum2 += w_[i] * w_[i];
      if (sum > 0 && sum * sum / sum2 >= options_.resample_ess * count) continue;
      for (auto& a : scratch_) a.clear();
      ResampleComponent(c, count);
      for (int j = 0; j < count; ++j) {
        const int i = c.begin + j;
        x_[i] = scratch_[0][j], y_[i] = scratch_[1][j], theta_[i] = scratch_[2][j];
        w_[i] = std::exp(c.log_weight) / count;
        if (inject > 0 && rng_.Uniform() < inject) SampleFree(i);
      }
      resampled = true;
    }
    return resampled;
  }
  if (EffectiveSampleSize(w_) >= options_.resample_ess * size()) return false;
  ResampleTo(size());
  for (int i = 0; i < size(); ++i)
    if (inject > 0 && rng_.Uniform() < inject) SampleFree(i);
  return true;
}

void LaserMcl::ResampleTo(int n) {
  if (n < 1) throw std::invalid_argument("LaserMcl::ResampleTo: expected n >= 1");
  if (components_.size() > 1) {
    // Each component keeps its share of the particles (largest remainders; a component
    // left with none is dropped).
    std::vector<int> counts;
    std::vector<double> log_weights, remainder;
    int given = 0;
    for (const Component& c : components_) {
      const double share = static_cast<double>(n) * (c.end - c.begin) / size();
      counts.push_back(static_cast<int>(share));
      remainder.push_back(share - counts.back());
      given += counts.back();
    }
    std::vector<size_t> order(counts.size());
    for (size_t c = 0; c < order.size(); ++c) order[c] = c;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return remainder[a] > remainder[b]; });
    for (size_t j = 0; given < n; ++j, ++given) ++counts[order[j % order.size()]];
    for (auto& a : scratch_) a.clear();
    std::vector<int> kept_counts;
    for (size_t c = 0; c < counts.size(); ++c) {
      if (counts[c] == 0) continue;
      ResampleComponent(components_[c], counts[c]);
      kept_counts.push_back(counts[c]);
      log_weights.push_back(components_[c].log_weight);
    }
    TakeScratch(kept_counts, log_weights);
    return;
  }
  SystematicResample(w_, &rng_, &resample_index_, n);
  std::vector<double>&x = scratch_[0], &y = scratch_[1], &th = scratch_[2];  // no allocation once grown
  x.resize(n), y.resize(n), th.resize(n);
  for (int i = 0; i < n; ++i) {
    const int j = resample_index_[i];
    x[i] = x_[j], y[i] = y_[j], th[i] = theta_[j];
  }
  x_.swap(x), y_.swap(y), theta_.swap(th);
  w_.assign(n, 1.0 / n);
  log_w_.resize(n);
  components_ = {{0, n, 0.0}};
}

PoseEstimate LaserMcl::Estimate() const {
  // Of the strongest component (the whole cloud unless it is a mixture).
  const Component* strongest = &components_[0];
  for (const Component& c : components_)
    if (c.log_weight > strongest->log_weight) strongest = &c;
  PoseEstimate e = ModeOf(strongest->begin, strongest->end);
  e.position_spread_m = WeightedPose(x_, y_, theta_, w_).position_spread_m;
  return e;
}

PoseEstimate LaserMcl::ModeOf(int begin, int end) const {
  // The strongest mode: around each of the heaviest few particles, the weight within
  // mode_radius_m; the estimate is the weighted mean of the heaviest neighbourhood.
  const int n = end - begin;
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = begin + i;
  const int candidates = std::min(n, 8);
  std::partial_sort(order.begin(), order.begin() + candidates, order.end(),
                    [&](int a, int b) { return w_[a] > w_[b]; });
  double best_mass = 0;
  PoseEstimate best;
  for (int k = 0; k < candidates; ++k) {
    const int c = order[k];
    double mass = 0, sx = 0, sy = 0, sc = 0, ss = 0;
    for (int i = begin; i < end; ++i) {
      const double dx = x_[i] - x_[c], dy = y_[i] - y_[c];
      if (dx * dx + dy * dy > r2) continue;
      mass += w_[i];
      sx += w_[i] * x_[i], sy += w_[i] * y_[i];
      sc += w_[i] * std::cos(theta_[i]), ss += w_[i] * std::sin(theta_[i]);
    }
    if (mass <= best_mass) continue;
    best_mass = mass;
    best.x = sx / mass;
    best.y = sy / mass;
    best.theta = sc == 0 && ss == 0 ? 0.0 : std::atan2(ss, sc);
  }
  return best;
}

}  // namespace semloc
