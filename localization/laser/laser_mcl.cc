#include "localization/laser/laser_mcl.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/angles.h"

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
  augmented_.Reset();
}

void LaserMcl::InitializeAround(double x, double y, double theta, double radius_m, double half_angle_rad,
                                double fraction) {
  InitializeAround({PoseHypothesis{x, y, theta, 1.0}}, radius_m, half_angle_rad, fraction);
}

void LaserMcl::InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m,
                                double half_angle_rad, double fraction) {
  if (hypotheses.empty()) throw std::invalid_argument("LaserMcl::InitializeAround: no hypothesis");
  std::vector<double> cdf;
  double total = 0;
  for (const PoseHypothesis& h : hypotheses) cdf.push_back(total += std::max(0.0, h.weight));
  if (!(total > 0)) throw std::invalid_argument("LaserMcl::InitializeAround: weights sum to zero");
  for (int i = 0; i < size(); ++i) {
    if (fraction < 1 && !(rng_.Uniform() < fraction)) continue;  // this particle stays
    size_t k = 0;
    if (hypotheses.size() > 1) {
      const double u = rng_.Uniform() * total;
      k = std::min(hypotheses.size() - 1, static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()));
    }
    SampleAround(i, hypotheses[k], radius_m, half_angle_rad);
  }
  std::fill(w_.begin(), w_.end(), 1.0 / size());
  augmented_.Reset();
}

void LaserMcl::SampleAround(int i, const PoseHypothesis& h, double radius_m, double half_angle_rad) {
  // Uniform over the disc, preferring free cells (a few tries, then anywhere in it).
  for (int attempt = 0; attempt < 20; ++attempt) {
    const double r = radius_m * std::sqrt(rng_.Uniform()), a = rng_.Uniform(-kPi, kPi);
    x_[i] = h.x + r * std::cos(a);
    y_[i] = h.y + r * std::sin(a);
    int cx, cy;
    if (grid_.CellOf(x_[i], y_[i], &cx, &cy) && grid_.at(cx, cy) == OccupancyGrid::kFree) break;
  }
  theta_[i] = WrapAngle(h.theta + rng_.Uniform(-half_angle_rad, half_angle_rad));
}

int LaserMcl::MoveMode(double x, double y, const PoseHypothesis& to, double radius_m, double half_angle_rad) {
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  int moved = 0;
  for (int i = 0; i < size(); ++i) {
    const double dx = x_[i] - x, dy = y_[i] - y;
    if (dx * dx + dy * dy > r2) continue;
    SampleAround(i, to, radius_m, half_angle_rad);
    ++moved;
  }
  return moved;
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

LaserMcl::ScanBeams LaserMcl::Beams(const LaserScan& scan, int max_beams, double independent_beams) {
  ScanBeams b;
  std::vector<int> valid;
  const int n = ScanEndpoints(scan, max_beams, &valid, &b.ex, &b.ey);
  if (n > 0) b.scale = std::min(1.0, independent_beams / n);
  return b;
}

LaserMcl::ScanBeams LaserMcl::Beams(const LaserScan& scan) const {
  return Beams(scan, options_.max_beams, options_.independent_beams);
}

double LaserMcl::LogLikelihood(const ScanBeams& b, double x, double y, double theta) const {
  if (b.ex.empty()) return NAN;
  return b.scale * field_.LogLikelihood(x, y, theta, b.ex.data(), b.ey.data(), static_cast<int>(b.ex.size()));
}

double LaserMcl::ScanLogLikelihood(const LaserScan& scan, double x, double y, double theta) const {
  return LogLikelihood(Beams(scan), x, y, theta);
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
  NormalizeFromLog(log_w_, &w_, options_.threads);
  return true;
}

bool LaserMcl::ResampleIfNeeded() {
  if (EffectiveSampleSize(w_) >= options_.resample_ess * size()) return false;
  const double inject = augmented_.InjectionProbability();
  ResampleTo(size());
  for (int i = 0; i < size(); ++i)
    if (inject > 0 && rng_.Uniform() < inject) SampleFree(i);
  return true;
}

void LaserMcl::ResampleTo(int n) {
  if (n < 1) throw std::invalid_argument("LaserMcl::ResampleTo: expected n >= 1");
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
}

PoseEstimate LaserMcl::Neighbourhood(double cx, double cy, double* mass) const {
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  double m = 0, sx = 0, sy = 0, sc = 0, ss = 0;
  for (int i = 0; i < size(); ++i) {
    const double dx = x_[i] - cx, dy = y_[i] - cy;
    if (dx * dx + dy * dy > r2) continue;
    m += w_[i];
    sx += w_[i] * x_[i], sy += w_[i] * y_[i];
    sc += w_[i] * std::cos(theta_[i]), ss += w_[i] * std::sin(theta_[i]);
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

std::vector<int> LaserMcl::SystematicPicks(int count) const {
  std::vector<int> picks;
  double cumulative = 0;
  int i = 0;
  for (int c = 0; c < count && size() > 0; ++c) {
    const double u = (c + 0.5) / count;
    while (i < size() - 1 && cumulative + w_[i] < u) cumulative += w_[i++];
    picks.push_back(i);
  }
  return picks;
}

std::vector<PoseHypothesis> LaserMcl::Clusters(const std::vector<int>& candidates) const {
  const double r2 = options_.mode_radius_m * options_.mode_radius_m;
  std::vector<PoseHypothesis> clusters;
  std::vector<int> centres;  // the particles the clusters were grown around
  for (const int i : candidates) {
    const bool known = std::any_of(centres.begin(), centres.end(), [&](int j) {
      const double dx = x_[i] - x_[j], dy = y_[i] - y_[j];
      return dx * dx + dy * dy <= r2;
    });
    if (known) continue;
    centres.push_back(i);
    double mass;
    const PoseEstimate e = Neighbourhood(x_[i], y_[i], &mass);
    clusters.push_back({e.x, e.y, e.theta, mass});
  }
  return clusters;
}

PoseEstimate LaserMcl::StrongestMode(double* best_mass) const {
  // Neighbourhoods around the heaviest few particles and around particles picked
  // systematically by weight (a mode of mass m gets about 16 m of those picks); the
  // estimate is the heaviest. The heaviest particles alone can all sit in a light mode
  // that fits a little better than a heavy one.
  const int n = size();
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  const int heaviest = std::min(n, 8);
  std::partial_sort(order.begin(), order.begin() + heaviest, order.end(),
                    [&](int a, int b) { return w_[a] > w_[b]; });
  order.resize(heaviest);
  for (const int i : SystematicPicks(16)) order.push_back(i);
  *best_mass = 0;
  PoseEstimate best;
  for (const PoseHypothesis& c : Clusters(order)) {
    if (c.weight <= *best_mass) continue;
    *best_mass = c.weight;
    best.x = c.x, best.y = c.y, best.theta = c.theta;
  }
  return best;
}

std::vector<PoseHypothesis> LaserMcl::Modes(double min_mass) const {
  std::vector<PoseHypothesis> modes;
  for (const PoseHypothesis& c : Clusters(SystematicPicks(64)))  // a mode of mass m gets about 64 m picks
    if (c.weight >= min_mass) modes.push_back(c);
  std::stable_sort(modes.begin(), modes.end(),
                   [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.weight > b.weight; });
  return modes;
}

PoseEstimate LaserMcl::Estimate() const {
  double mass;
  PoseEstimate best = StrongestMode(&mass);
  best.position_spread_m = WeightedPose(x_, y_, theta_, w_).position_spread_m;
  return best;
}

PoseEstimate LaserMcl::EstimateNear(const PoseEstimate& previous) const {
  double best_mass;
  PoseEstimate e = StrongestMode(&best_mass);
  if (options_.mode_switch_ratio > 1) {
    double near_mass;
    const PoseEstimate near = Neighbourhood(previous.x, previous.y, &near_mass);
    if (near_mass > 0 && best_mass <= options_.mode_switch_ratio * near_mass) e = near;
  }
  e.position_spread_m = WeightedPose(x_, y_, theta_, w_).position_spread_m;
  return e;
}

}  // namespace semloc
