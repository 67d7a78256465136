#include "localization/laser/laser_mcl.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SEMLOC_LIKELIHOOD_AVX2 1
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/angles.h"
#include "core/error.h"

namespace semloc {

LikelihoodField::LikelihoodField(const OccupancyGrid& grid, const LikelihoodFieldOptions& o)
    : frame_(grid), width_(grid.width), height_(grid.height), inv_resolution_(static_cast<float>(1 / grid.resolution_m)) {
  frame_.cells.clear();
  const std::vector<float> cells = ObstacleDistanceCells(grid);
  const double uniform = o.z_rand / o.range_max_m;
  const double norm = 1.0 / (std::sqrt(2 * kPi) * o.sigma_hit_m);
  distance_.resize(static_cast<size_t>(width_) * height_);
  log_p_.resize(distance_.size());
  for (int cy = 0; cy < height_; ++cy) {
    for (int cx = 0; cx < width_; ++cx) {
      const size_t i = static_cast<size_t>(cy) * width_ + cx;
      const double d = cells[i] * grid.resolution_m;
      distance_[i] = static_cast<float>(d);
      log_p_[i] = static_cast<float>(
          o.unknown_space && grid.at(cx, cy) == OccupancyGrid::kUnknown
              ? -std::log(o.range_max_m)
              : std::log(o.z_hit * norm * std::exp(-d * d / (2 * o.sigma_hit_m * o.sigma_hit_m)) + uniform));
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

namespace {

// A particle's pose in cell units, as LogLikelihood computes it.
struct CellPose {
  float px, py, c, s;
};

#ifdef SEMLOC_LIKELIHOOD_AVX2
// Eight particles' sums: lane j is LogLikelihood's loop for pose[j], operation for
// operation (a + b * e - c * f evaluated left to right, no FMA, the comparisons false
// for NaN as the scalar ones), the cell read by a masked gather.
__attribute__((target("avx2"))) void EightSums(const CellPose* pose, const float* ex, const float* ey, int n,
                                               const float* table, int width, float w, float h, float outside,
                                               float* out) {
  alignas(32) float px[8], py[8], c[8], s[8];
  for (int j = 0; j < 8; ++j) px[j] = pose[j].px, py[j] = pose[j].py, c[j] = pose[j].c, s[j] = pose[j].s;
  const __m256 PX = _mm256_load_ps(px), PY = _mm256_load_ps(py), C = _mm256_load_ps(c), S = _mm256_load_ps(s);
  const __m256 zero = _mm256_setzero_ps(), W = _mm256_set1_ps(w), H = _mm256_set1_ps(h);
  const __m256 outside8 = _mm256_set1_ps(outside);
  const __m256i width8 = _mm256_set1_epi32(width);
  __m256 sum = _mm256_setzero_ps();
  for (int k = 0; k < n; ++k) {
    const __m256 EX = _mm256_set1_ps(ex[k]), EY = _mm256_set1_ps(ey[k]);
    const __m256 cx = _mm256_sub_ps(_mm256_add_ps(PX, _mm256_mul_ps(C, EX)), _mm256_mul_ps(S, EY));
    const __m256 cy = _mm256_add_ps(_mm256_add_ps(PY, _mm256_mul_ps(S, EX)), _mm256_mul_ps(C, EY));
    const __m256 inside = _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps(cx, zero, _CMP_GE_OQ), _mm256_cmp_ps(cy, zero, _CMP_GE_OQ)),
        _mm256_and_ps(_mm256_cmp_ps(cx, W, _CMP_LT_OQ), _mm256_cmp_ps(cy, H, _CMP_LT_OQ)));
    const __m256i cell = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_cvttps_epi32(cy), width8), _mm256_cvttps_epi32(cx));
    sum = _mm256_add_ps(sum, _mm256_mask_i32gather_ps(outside8, table, cell, inside, 4));
  }
  _mm256_storeu_ps(out, sum);
}
#endif

}  // namespace

void LikelihoodField::LogLikelihoods(const double* x, const double* y, const double* theta, int begin, int end,
                                     const float* ex, const float* ey, int n, double* out,
                                     const HeadingTrig* trig) const {
  int i = begin;
#ifdef SEMLOC_LIKELIHOOD_AVX2
  // The gather's cell index is a 32-bit int.
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2 && static_cast<int64_t>(width_) * height_ <= std::numeric_limits<int32_t>::max()) {
    const float w = static_cast<float>(width_), h = static_cast<float>(height_);
    // OccupancyGrid::ToGrid's expression, its cos and sin of the grid's yaw taken once.
    const double c0 = std::cos(frame_.origin_yaw), s0 = std::sin(frame_.origin_yaw);
    for (; i + 8 <= end; i += 8) {
      CellPose pose[8];
      for (int j = 0; j < 8; ++j) {
        const double dx = x[i + j] - frame_.origin_x, dy = y[i + j] - frame_.origin_y;
        const double gx = c0 * dx + s0 * dy, gy = -s0 * dx + c0 * dy;
        double ct, st;
        if (trig) {
          ct = trig->c(i + j), st = trig->s(i + j);
        } else {
          const double th = theta[i + j] - frame_.origin_yaw;
          ct = std::cos(th), st = std::sin(th);
        }
        pose[j] = {static_cast<float>(gx) * inv_resolution_, static_cast<float>(gy) * inv_resolution_,
                   static_cast<float>(ct) * inv_resolution_, static_cast<float>(st) * inv_resolution_};
      }
      float sums[8];
      EightSums(pose, ex, ey, n, log_p_.data(), width_, w, h, log_p_outside_, sums);
      for (int j = 0; j < 8; ++j) out[i + j] = sums[j];
    }
  }
#endif
  for (; i < end; ++i) out[i] = LogLikelihood(x[i], y[i], theta[i], ex, ey, n);
}

void LikelihoodField::Terms(double x, double y, double theta, const float* ex, const float* ey, int n, float near_m,
                            float* log_p, uint8_t* near) const {
  const Eigen::Vector2d g = frame_.ToGrid(x, y);
  const double th = theta - frame_.origin_yaw;
  const float px = static_cast<float>(g.x()) * inv_resolution_, py = static_cast<float>(g.y()) * inv_resolution_;
  const float c = static_cast<float>(std::cos(th)) * inv_resolution_, s = static_cast<float>(std::sin(th)) * inv_resolution_;
  const float w = static_cast<float>(width_), h = static_cast<float>(height_);
  for (int k = 0; k < n; ++k) {
    const float cx = px + c * ex[k] - s * ey[k];
    const float cy = py + s * ex[k] + c * ey[k];
    if (cx >= 0 && cy >= 0 && cx < w && cy < h) {
      const size_t i = static_cast<size_t>(static_cast<int>(cy)) * width_ + static_cast<int>(cx);
      log_p[k] = log_p_[i];
      near[k] = distance_[i] < near_m;
    } else {
      log_p[k] = log_p_outside_;
      near[k] = 0;
    }
  }
}

BeamModel::BeamModel(const OccupancyGrid& grid, const BeamModelOptions& options)
    : grid_(grid), options_(options), log_norm_(-std::log(std::sqrt(2 * kPi) * options.sigma_hit_m)) {}

double BeamModel::RayCast(double x, double y, double angle) const {
  // Amanatides & Woo in cell units of the grid frame.
  const Eigen::Vector2d g = grid_.ToGrid(x, y) / grid_.resolution_m;
  const double a = angle - grid_.origin_yaw, dx = std::cos(a), dy = std::sin(a);
  const double max_cells = options_.range_max_m / grid_.resolution_m;
  int cx = static_cast<int>(std::floor(g.x())), cy = static_cast<int>(std::floor(g.y()));
  const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double t_dx = dx != 0 ? std::abs(1 / dx) : inf, t_dy = dy != 0 ? std::abs(1 / dy) : inf;
  double t_x = dx != 0 ? ((dx > 0 ? cx + 1 - g.x() : g.x() - cx) * t_dx) : inf;
  double t_y = dy != 0 ? ((dy > 0 ? cy + 1 - g.y() : g.y() - cy) * t_dy) : inf;
  double t = 0;
  while (t <= max_cells) {
    if (grid_.Contains(cx, cy) && grid_.at(cx, cy) == OccupancyGrid::kOccupied) {
      return std::min(t, max_cells) * grid_.resolution_m;
    }
    if (t_x < t_y) {
      t = t_x, t_x += t_dx, cx += step_x;
    } else {
      t = t_y, t_y += t_dy, cy += step_y;
    }
  }
  return options_.range_max_m;
}

double BeamModel::LogLikelihood(double x, double y, double theta, const float* ex, const float* ey, int n, double ox,
                                double oy) const {
  const BeamModelOptions& o = options_;
  const double inv_var = 1 / (o.sigma_hit_m * o.sigma_hit_m), uniform = o.z_rand / o.range_max_m;
  const double c = std::cos(theta), s = std::sin(theta);
  const double lx = x + c * ox - s * oy, ly = y + s * ox + c * oy;  // the laser in the world
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double r = std::hypot(ex[k] - ox, ey[k] - oy);
    const double expected = RayCast(lx, ly, theta + std::atan2(ey[k] - oy, ex[k] - ox));
    const double d = r - expected;
    double p = o.z_hit * std::exp(log_norm_ - 0.5 * d * d * inv_var) + uniform;
    if (r < expected) p += o.z_short * o.lambda_short * std::exp(-o.lambda_short * r);
    sum += std::log(p);
  }
  return sum;
}

bool LaserMclOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "laser", constraint); };
  if (max_beams < 1) return fail("max_beams >= 1");
  if (!(independent_beams > 0)) return fail("independent_beams > 0");
  if (!(field.sigma_hit_m > 0)) return fail("field.sigma_hit_m > 0");
  if (!(field.z_hit >= 0 && field.z_rand >= 0 && field.z_hit + field.z_rand > 0))
    return fail("field.z_hit, z_rand >= 0 with a positive sum");
  if (!(field.range_max_m > 0)) return fail("field.range_max_m > 0");
  if (!(z_short >= 0) || !std::isfinite(z_short)) return fail("z_short >= 0");
  if (!(lambda_short > 0) || !std::isfinite(lambda_short)) return fail("lambda_short > 0");
  if (beam_skip && model != LaserSensorModel::kLikelihoodField) return fail("beam_skip only with the likelihood field");
  if (!(beam_skip_distance_m > 0) || !std::isfinite(beam_skip_distance_m)) return fail("beam_skip_distance_m > 0");
  if (!(beam_skip_threshold >= 0 && beam_skip_threshold <= 1)) return fail("beam_skip_threshold in [0, 1]");
  if (!(beam_skip_error_threshold >= 0 && beam_skip_error_threshold <= 1)) {
    return fail("beam_skip_error_threshold in [0, 1]");
  }
  return true;
}

LaserModel::LaserModel(const OccupancyGrid& grid, const LaserMclOptions& options)
    : options_(CheckedOptions(options)), field_(grid, options.field) {
  if (options.model == LaserSensorModel::kBeam) {
    beam_.emplace(grid, BeamModelOptions{options.field.z_hit, options.z_short, options.field.z_rand,
                                         options.field.sigma_hit_m, options.lambda_short, options.field.range_max_m});
  }
}

LaserMcl::LaserMcl(const OccupancyGrid& grid, const FilterOptions& filter, const LaserMclOptions& options)
    : grid_(grid), model_(grid, options), cloud_(filter, /*velocity=*/false, "laser_mcl") {
  for (int i = 0; i < grid.width * grid.height; ++i)
    if (grid.cells[i] == OccupancyGrid::kFree) free_cells_.push_back(i);
}

void LaserMcl::SampleFree(int i) {
  Rng& rng = *cloud_.rng();
  if (free_cells_.empty()) {
    cloud_.x[i] = cloud_.y[i] = 0;
  } else {
    const int cell = free_cells_[rng.UniformInt(static_cast<int>(free_cells_.size()))];
    const Eigen::Vector2d c = grid_.CellCentre(cell % grid_.width, cell / grid_.width);
    cloud_.x[i] = c.x() + rng.Uniform(-0.5, 0.5) * grid_.resolution_m;
    cloud_.y[i] = c.y() + rng.Uniform(-0.5, 0.5) * grid_.resolution_m;
  }
  cloud_.theta[i] = rng.Uniform(-kPi, kPi);
}

void LaserMcl::InitializeUniform() {
  cloud_.Initialize([this](int i) { SampleFree(i); });
}

void LaserMcl::InitializeAround(double x, double y, double theta, double radius_m, double half_angle_rad,
                                double fraction) {
  InitializeAround({PoseHypothesis{x, y, theta, 1.0}}, radius_m, half_angle_rad, fraction);
}

void LaserMcl::InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m,
                                double half_angle_rad, double fraction) {
  cloud_.SeedAround(hypotheses, fraction,
                    [&](int i, const PoseHypothesis& h) { SampleAround(i, h, radius_m, half_angle_rad); });
}

void LaserMcl::SampleAround(int i, const PoseHypothesis& h, double radius_m, double half_angle_rad) {
  // Uniform over the disc, preferring free cells (a few tries, then anywhere in it).
  Rng& rng = *cloud_.rng();
  for (int attempt = 0; attempt < 20; ++attempt) {
    const double r = radius_m * std::sqrt(rng.Uniform()), a = rng.Uniform(-kPi, kPi);
    cloud_.x[i] = h.x + r * std::cos(a);
    cloud_.y[i] = h.y + r * std::sin(a);
    int cx, cy;
    if (grid_.CellOf(cloud_.x[i], cloud_.y[i], &cx, &cy) && grid_.at(cx, cy) == OccupancyGrid::kFree) break;
  }
  cloud_.theta[i] = WrapAngle(h.theta + rng.Uniform(-half_angle_rad, half_angle_rad));
}

int LaserMcl::MoveHeaviestMode(const PoseHypothesis& to, double radius_m, double half_angle_rad) {
  const std::vector<int> members = cloud_.HeaviestMode();
  for (const int i : members) SampleAround(i, to, radius_m, half_angle_rad);
  return static_cast<int>(members.size());
}

void LaserMcl::PredictOdometry(const OdomSample& previous, const OdomSample& current) {
  SampleOdometryMotion(previous, current, filter_options().odometry, cloud_.rng(), &cloud_.x, &cloud_.y, &cloud_.theta,
                       filter_options().threads);
}

namespace {

// Up to max_beams evenly spaced valid beams of the scan as endpoints in the robot frame
// (through the laser's mounting); returns their count (0: no valid beam).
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
    const double a = scan.mount_yaw + scan.angle_min + k * scan.angle_increment;
    (*ex)[j] = static_cast<float>(scan.mount_x + scan.ranges[k] * std::cos(a));
    (*ey)[j] = static_cast<float>(scan.mount_y + scan.ranges[k] * std::sin(a));
  }
  return n;
}

}  // namespace

LaserModel::ScanBeams LaserModel::Beams(const LaserScan& scan, int max_beams, double independent_beams) {
  ScanBeams b;
  std::vector<int> valid;
  const int n = ScanEndpoints(scan, max_beams, &valid, &b.ex, &b.ey);
  if (n > 0) b.scale = std::min(1.0, independent_beams / n);
  b.ox = scan.mount_x, b.oy = scan.mount_y;
  return b;
}

LaserModel::ScanBeams LaserModel::Beams(const LaserScan& scan) const {
  return Beams(scan, options_.max_beams, options_.independent_beams);
}

double LaserModel::LogLikelihood(const ScanBeams& b, double x, double y, double theta) const {
  if (b.ex.empty()) return NAN;
  const int n = static_cast<int>(b.ex.size());
  return b.scale * (beam_ ? beam_->LogLikelihood(x, y, theta, b.ex.data(), b.ey.data(), n, b.ox, b.oy)
                          : field_.LogLikelihood(x, y, theta, b.ex.data(), b.ey.data(), n));
}

double LaserMcl::ScanLogLikelihood(const LaserScan& scan, double x, double y, double theta) const {
  return model_.LogLikelihood(model_.Beams(scan), x, y, theta);
}

bool LaserMcl::Update(const LaserScan& scan) { return model_.Weigh(scan, &cloud_); }

bool LaserModel::Weigh(const LaserScan& scan, ParticleCloud* cloud, int channel) {
  const int n = ScanEndpoints(scan, options_.max_beams, &valid_beams_, &ex_, &ey_);  // reused: no allocation
  if (n == 0) return false;
  const int np = cloud->size();
  mean_terms_.resize(np);
  log_weights_.resize(np);
  const std::vector<double>&x = cloud->x, &y = cloud->y, &theta = cloud->theta, &w = cloud->w;
  if (options_.beam_skip && !beam_ && cloud->Estimate().localized) return WeighSkippingBeams(n, cloud, channel);
  const double scale = std::min(1.0, options_.independent_beams / n);
  // The headings' cos and sin, which the estimate reads next, when the field's are theirs.
  HeadingTrig* trig = !beam_ && field_.HeadingsUnrotated() ? cloud->heading_trig() : nullptr;
  if (trig) trig->Fit(np);
  ParallelBlocks(np, cloud->options().threads, [&](int begin, int end) {
    // The scan's log-likelihoods first (into log_weights_), then the weights from them.
    if (trig)
      for (int i = begin; i < end; ++i) trig->Take(i, theta[i]);
    if (!beam_) field_.LogLikelihoods(x.data(), y.data(), theta.data(), begin, end, ex_.data(), ey_.data(), n,
                                      log_weights_.data(), trig);
    // After a resampling every weight is the same: its log is taken once (the same bits).
    double w_last = std::nan(""), log_w_last = 0;
    for (int i = begin; i < end; ++i) {
      const double ll = beam_ ? beam_->LogLikelihood(x[i], y[i], theta[i], ex_.data(), ey_.data(), n, scan.mount_x,
                                                     scan.mount_y)
                              : log_weights_[i];
      mean_terms_[i] = w[i] * std::exp(ll / n);
      if (!(w[i] == w_last)) w_last = w[i], log_w_last = std::log(w[i]);
      log_weights_[i] = log_w_last + scale * ll;
    }
  });
  double mean_like = 0;  // summed in particle order: the same for any thread count
  for (int i = 0; i < np; ++i) mean_like += mean_terms_[i];
  mean_beam_likelihood_ = mean_like;
  cloud->SetLogWeights(log_weights_, mean_like, channel);
  return true;
}

bool LaserModel::WeighSkippingBeams(int n, ParticleCloud* cloud, int channel) {
  // AMCL's likelihood_field_prob with do_beamskip: every particle's per-beam terms, the
  // share of particles for which each beam ends near an obstacle, then the sum over the
  // beams that enough particles agree on.
  const int np = cloud->size();
  beam_log_p_.resize(static_cast<size_t>(np) * n);
  beam_near_.resize(static_cast<size_t>(np) * n);
  const std::vector<double>&x = cloud->x, &y = cloud->y, &theta = cloud->theta, &w = cloud->w;
  const float near_m = static_cast<float>(options_.beam_skip_distance_m);
  ParallelBlocks(np, cloud->options().threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const size_t row = static_cast<size_t>(i) * n;
      field_.Terms(x[i], y[i], theta[i], ex_.data(), ey_.data(), n, near_m, &beam_log_p_[row], &beam_near_[row]);
    }
  });
  std::vector<int> agree(n, 0);
  for (int i = 0; i < np; ++i)
    for (int k = 0; k < n; ++k) agree[k] += beam_near_[static_cast<size_t>(i) * n + k];
  std::vector<uint8_t> use(n);
  int used = 0;
  for (int k = 0; k < n; ++k) {
    use[k] = agree[k] > options_.beam_skip_threshold * np;
    used += use[k];
  }
  if (n - used >= options_.beam_skip_error_threshold * n) {  // the cloud may be wrong: every beam counts
    std::fill(use.begin(), use.end(), uint8_t{1});
    used = n;
  }
  skipped_beams_ += n - used;
  const double scale = std::min(1.0, options_.independent_beams / used);
  ParallelBlocks(np, cloud->options().threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const float* terms = &beam_log_p_[static_cast<size_t>(i) * n];
      float sum = 0;
      for (int k = 0; k < n; ++k)
        if (use[k]) sum += terms[k];
      mean_terms_[i] = w[i] * std::exp(sum / used);
      log_weights_[i] = std::log(w[i]) + scale * sum;
    }
  });
  double mean_like = 0;  // summed in particle order: the same for any thread count
  for (int i = 0; i < np; ++i) mean_like += mean_terms_[i];
  mean_beam_likelihood_ = mean_like;
  cloud->SetLogWeights(log_weights_, mean_like, channel);
  return true;
}

bool LaserMcl::ResampleIfNeeded() {
  return cloud_.ResampleIfNeeded([this](int i) { SampleFree(i); });
}

}  // namespace semloc
