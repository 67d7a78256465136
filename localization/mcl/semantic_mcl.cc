#include "localization/mcl/semantic_mcl.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/angles.h"
#include "core/geometry2d.h"
#include "core/error.h"

namespace semloc {
namespace {

// The unit direction (map frame) from a camera to the centre of the box a footprint
// projects to: the bisector of the directions to the footprint's two silhouette corners,
// which is the midpoint of the azimuths it spans (sim/sensors/camera_model.cc, ProjectBox).
// (mx, my): the object's centre minus the camera; (c, s): cos and sin of the object's
// yaw; (a, b): its half extents along its own x and y. Returns whether the camera stands
// on the footprint (then there is no box). Selects, no branches: it vectorises.
inline bool BoxCentreDirection(double mx, double my, double c, double s, double a, double b, double* ux,
                               double* uy) {
  const double lx = -(c * mx + s * my), ly = s * mx - c * my;  // the camera in the object's frame
  // (the sign of lx matters only where |lx| > a, so copysign's at lx = -0 is as good)
  const double sx = std::copysign(a, lx), sy = std::copysign(b, ly);
  const bool inx = std::abs(lx) <= a, iny = std::abs(ly) <= b;
  // Beside a side, the silhouette is that side's two corners; off a corner region, the two
  // corners next to the nearest one.
  const double c1x = (inx & !iny) ? a : sx, c1y = iny ? b : (inx ? sy : -sy);
  const double c2x = iny ? sx : (inx ? -a : -sx), c2y = iny ? -b : sy;
  const double e1x = c1x - lx, e1y = c1y - ly, e2x = c2x - lx, e2y = c2y - ly;
  // The bisector of e1 and e2 is |e2| e1 + |e1| e2.
  const double r1 = std::sqrt(e1x * e1x + e1y * e1y), r2 = std::sqrt(e2x * e2x + e2y * e2y);
  const double hx = r2 * e1x + r1 * e2x, hy = r2 * e1y + r1 * e2y;
  const double ih = 1.0 / std::sqrt(std::max(hx * hx + hy * hy, 1e-30));
  *ux = (c * hx - s * hy) * ih;
  *uy = (s * hx + c * hy) * ih;
  return inx & iny;
}

}  // namespace

bool SemanticMclOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "semantic", constraint); };
  if (!(bearing_sigma_rad > 0) || !std::isfinite(bearing_sigma_rad)) return fail("bearing_sigma_rad > 0");
  if (!(outlier_prob > 0 && outlier_prob < 1)) return fail("outlier_prob in (0, 1)");
  if (!(max_range_m > 0) || !std::isfinite(max_range_m)) return fail("max_range_m > 0");
  if (!(smoothing_lambda > 0) || !std::isfinite(smoothing_lambda)) return fail("smoothing_lambda > 0");
  if (!(occlusion_cell_m >= 0.01) || !std::isfinite(occlusion_cell_m)) return fail("occlusion_cell_m >= 0.01");
  if (std::isnan(occlusion_height_m)) return fail("occlusion_height_m a number");
  if (!(detection_prob >= 0 && detection_prob < 1)) return fail("detection_prob in [0, 1)");
  if (!(miss_gate_rad > 0 && miss_gate_rad <= kPi)) return fail("miss_gate_rad in (0, pi]");
  if (!(drift_sigma_rad >= 0 && drift_sigma_rad <= kPi)) return fail("drift_sigma_rad in [0, pi]");
  if (!(drift_tau_s > 0) || !std::isfinite(drift_tau_s)) return fail("drift_tau_s > 0");
  if (!(gyro_bias_sigma_rad_s >= 0 && gyro_bias_sigma_rad_s <= 1)) return fail("gyro_bias_sigma_rad_s in [0, 1]");
  if (!(gyro_bias_walk_rad_s_sqrt_s >= 0 && gyro_bias_walk_rad_s_sqrt_s <= 1))
    return fail("gyro_bias_walk_rad_s_sqrt_s in [0, 1]");
  for (const double v : {gyro_noise_rad_sqrt_s, velocity_noise_m_s_sqrt_s, position_noise_m_sqrt_s,
                         initial_speed_sigma_m_s})
    if (!(v >= 0) || !std::isfinite(v)) return fail("IMU motion noise and initial_speed_sigma_m_s >= 0");
  return true;
}

SemanticMcl::SemanticMcl(const FloorPlan& map, const FilterOptions& filter, const SemanticMclOptions& options)
    : map_(map), options_(CheckedOptions(options)), cloud_(filter, /*velocity=*/true, "mcl") {
  for (const MapObject& o : map_.objects) {
    auto it = std::find(class_names_.begin(), class_names_.end(), o.class_name);
    size_t c = it - class_names_.begin();
    if (it == class_names_.end()) {
      class_names_.push_back(o.class_name);
      obj_x_.emplace_back();
      obj_y_.emplace_back();
    }
    obj_x_[c].push_back(o.x);
    obj_y_[c].push_back(o.y);
  }
  BuildIndex();
  box_cos_.resize(objects_), box_sin_.resize(objects_), box_a_.resize(objects_), box_b_.resize(objects_);
  std::vector<int> next = class_offset_;
  for (const MapObject& o : map_.objects) {
    const int id = next[std::find(class_names_.begin(), class_names_.end(), o.class_name) - class_names_.begin()]++;
    box_cos_[id] = std::cos(o.yaw), box_sin_[id] = std::sin(o.yaw);
    box_a_[id] = std::abs(o.size.x()) / 2, box_b_[id] = std::abs(o.size.y()) / 2;
  }
  if (options_.drift_sigma_rad > 0 && objects_ > 0) {
    drift_block_ = cloud_.AddBlock(2 * objects_);
  }
  if (options_.gyro_bias_sigma_rad_s > 0 || options_.gyro_bias_walk_rad_s_sqrt_s > 0) gyro_bias_block_ = cloud_.AddBlock(1);
  for (int i = 0; i < size(); ++i) ResetStates(i);
  BuildLikelihoodTable();
  lo_ = Eigen::Vector2d::Constant(INFINITY);
  hi_ = Eigen::Vector2d::Constant(-INFINITY);
  for (const Wall& w : map_.walls)
    for (const auto& p : w.points) lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
  if (options_.occlusion) BuildVisibility();
}

double SemanticMcl::VisibilityTableEntries(const FloorPlan& map, const SemanticMclOptions& options) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Wall& w : map.walls)
    for (const auto& p : w.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (!std::isfinite(lo.x()) || map.objects.empty()) return 0;
  const double w = std::ceil((hi.x() - lo.x()) / options.occlusion_cell_m) + 1;
  const double h = std::ceil((hi.y() - lo.y()) / options.occlusion_cell_m) + 1;
  return w * h * static_cast<double>(map.objects.size());
}

void SemanticMcl::BuildVisibility() {
  const double entries = VisibilityTableEntries(map_, options_);
  if (entries == 0) return;  // no walls: nothing hides anything
  // A bound on the table, so that a fine cell over a large map is an error, not an
  // allocation that never ends.
  if (entries > kMaxVisibilityEntries) {
    throw std::invalid_argument("Violated constraint: semantic.occlusion_cell_m: a visibility table of " +
                                std::to_string(static_cast<long long>(entries)) + " entries (cells x objects) is " +
                                "over 2^28; take a larger cell");
  }
  vis_cell_m_ = options_.occlusion_cell_m;
  vis_x0_ = lo_.x(), vis_y0_ = lo_.y();
  vis_w_ = static_cast<int>(std::ceil((hi_.x() - lo_.x()) / vis_cell_m_)) + 1;
  vis_h_ = static_cast<int>(std::ceil((hi_.y() - lo_.y()) / vis_cell_m_)) + 1;
  struct Occluder {
    Eigen::Vector2d a, b;
    int owner;  // the object's id; -1: a wall
  };
  std::vector<Occluder> segments;
  for (const Wall& wall : map_.walls)
    for (size_t k = 1; k < wall.points.size(); ++k) segments.push_back({wall.points[k - 1], wall.points[k], -1});
  std::vector<Eigen::Vector2d> objects(objects_);
  std::vector<int> in_class(obj_x_.size(), 0);
  for (const MapObject& o : map_.objects) {  // ids in the map's order within each class, as in the constructor
    const int c = static_cast<int>(std::find(class_names_.begin(), class_names_.end(), o.class_name) - class_names_.begin());
    const int id = class_offset_[c] + in_class[c]++;
    objects[id] = {o.x, o.y};
    if (o.z + o.size.z() <= options_.occlusion_height_m) continue;
    const std::vector<Eigen::Vector2d> f = Footprint(o);
    for (size_t k = 0; k < f.size(); ++k) segments.push_back({f[k], f[(k + 1) % f.size()], id});
  }
  const double r2max = options_.max_range_m * options_.max_range_m;
  visible_.assign(static_cast<size_t>(vis_w_) * vis_h_ * objects_, 0);
  for (int cy = 0; cy < vis_h_; ++cy)
    for (int cx = 0; cx < vis_w_; ++cx) {
      const Eigen::Vector2d p(vis_x0_ + (cx + 0.5) * vis_cell_m_, vis_y0_ + (cy + 0.5) * vis_cell_m_);
      uint8_t* row = &visible_[(static_cast<size_t>(cy) * vis_w_ + cx) * objects_];
      for (int id = 0; id < objects_; ++id) {
        const Eigen::Vector2d d = objects[id] - p;
        const double length = d.norm();
        if (length * length > r2max) continue;  // out of range: no candidate anyway
        if (length <= SemanticMclOptions::kOcclusionEndM) {
          row[id] = 1;
          continue;
        }
        const Eigen::Vector2d end = p + d * (1 - SemanticMclOptions::kOcclusionEndM / length);
        bool hidden = false;
        for (const Occluder& seg : segments)
          if (seg.owner != id && (hidden = SegmentsIntersect(p, end, seg.a, seg.b))) break;
        row[id] = !hidden;
      }
    }
}

int SemanticMcl::VisibilityRow(double x, double y) const {
  const double fx = std::floor((x - vis_x0_) / vis_cell_m_), fy = std::floor((y - vis_y0_) / vis_cell_m_);
  const int cx = static_cast<int>(std::clamp(fx, 0.0, vis_w_ - 1.0));
  const int cy = static_cast<int>(std::clamp(fy, 0.0, vis_h_ - 1.0));
  return cy * vis_w_ + cx;
}

void SemanticMcl::BuildIndex() {
  const int C = static_cast<int>(class_names_.size());
  class_count_.assign(C, 0);
  class_offset_.assign(C, 0);
  objects_ = 0;
  for (int c = 0; c < C; ++c) class_offset_[c] = objects_, objects_ += static_cast<int>(obj_x_[c].size());
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (int c = 0; c < C; ++c) {
    class_count_[c] = static_cast<int>(obj_x_[c].size());
    for (size_t j = 0; j < obj_x_[c].size(); ++j) {
      x0 = std::min(x0, obj_x_[c][j]), x1 = std::max(x1, obj_x_[c][j]);
      y0 = std::min(y0, obj_y_[c][j]), y1 = std::max(y1, obj_y_[c][j]);
    }
  }
  if (!std::isfinite(x0)) x0 = y0 = x1 = y1 = 0;
  cell_m_ = std::max(options_.max_range_m, 1e-3);
  grid_x0_ = x0, grid_y0_ = y0;
  grid_w_ = static_cast<int>(std::floor((x1 - x0) / cell_m_)) + 1;
  grid_h_ = static_cast<int>(std::floor((y1 - y0) / cell_m_)) + 1;
  auto cell_of = [&](double x, double y) {
    const int cx = std::min(grid_w_ - 1, static_cast<int>(std::floor((x - grid_x0_) / cell_m_)));
    const int cy = std::min(grid_h_ - 1, static_cast<int>(std::floor((y - grid_y0_) / cell_m_)));
    return cy * grid_w_ + cx;
  };
  // Counting sort by (cell, class); within a bucket objects keep the map's order.
  std::vector<int> count(static_cast<size_t>(grid_w_) * grid_h_ * C + 1, 0);
  for (int c = 0; c < C; ++c)
    for (size_t j = 0; j < obj_x_[c].size(); ++j) ++count[static_cast<size_t>(cell_of(obj_x_[c][j], obj_y_[c][j])) * C + c + 1];
  for (size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  cell_class_begin_ = count;
  sorted_x_.resize(count.back());
  sorted_y_.resize(count.back());
  sorted_id_.resize(count.back());
  for (int c = 0; c < C; ++c)
    for (size_t j = 0; j < obj_x_[c].size(); ++j) {
      const int at = count[static_cast<size_t>(cell_of(obj_x_[c][j], obj_y_[c][j])) * C + c]++;
      sorted_x_[at] = obj_x_[c][j];
      sorted_y_[at] = obj_y_[c][j];
      sorted_id_[at] = class_offset_[c] + static_cast<int>(j);
    }
}

void SemanticMcl::SampleFree(int i) {
  Rng& rng = *cloud_.rng();
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Eigen::Vector2d p(rng.Uniform(lo_.x(), hi_.x()), rng.Uniform(lo_.y(), hi_.y()));
    if (attempt < 999 && !InsideWorld(map_, p, 0.0)) continue;
    cloud_.x[i] = p.x();
    cloud_.y[i] = p.y();
    break;
  }
  cloud_.theta[i] = rng.Uniform(-kPi, kPi);
  cloud_.vx[i] = rng.Normal(options_.initial_speed_sigma_m_s);
  cloud_.vy[i] = rng.Normal(options_.initial_speed_sigma_m_s);
  ResetStates(i);
}

void SemanticMcl::ResetStates(int i) {
  if (drift_block_ >= 0) {
    double* row = cloud_.block(drift_block_, i);
    std::fill(row, row + objects_, 0.0);
    std::fill(row + objects_, row + 2 * objects_, options_.drift_sigma_rad * options_.drift_sigma_rad);
  }
  if (gyro_bias_block_ >= 0) *cloud_.block(gyro_bias_block_, i) = cloud_.rng()->Normal(options_.gyro_bias_sigma_rad_s);
}

double SemanticMcl::GyroBias(int i) const {
  if (i < 0 || i >= size()) throw std::out_of_range("SemanticMcl::GyroBias: no such particle");
  return gyro_bias_block_ >= 0 ? *cloud_.block(gyro_bias_block_, i) : 0.0;
}

std::array<double, 2> SemanticMcl::Drift(int i, int object) const {
  if (object < 0 || object >= static_cast<int>(map_.objects.size()) || i < 0 || i >= size())
    throw std::out_of_range("SemanticMcl::Drift: no such particle or object");
  if (drift_block_ < 0) return {0, 0};
  // The map's object order to ids (class by class, as the constructor numbers them).
  std::vector<int> next = class_offset_;
  int id = -1;
  for (int k = 0; k <= object; ++k) {
    const auto it = std::find(class_names_.begin(), class_names_.end(), map_.objects[static_cast<size_t>(k)].class_name);
    id = next[static_cast<size_t>(it - class_names_.begin())]++;
  }
  const double* row = cloud_.block(drift_block_, i);
  return {row[id], row[objects_ + id]};
}

void SemanticMcl::CarryDrift(double T) {
  if (drift_block_ < 0 || !(T > 0)) return;
  const double phi = std::exp(-T / options_.drift_tau_s);
  const double q = options_.drift_sigma_rad * options_.drift_sigma_rad * (1 - phi * phi);
  for (int i = 0; i < size(); ++i) {
    double* row = cloud_.block(drift_block_, i);
    for (int j = 0; j < objects_; ++j) row[j] *= phi;
    for (int j = objects_; j < 2 * objects_; ++j) row[j] = phi * phi * row[j] + q;
  }
}

double SemanticMcl::DriftLogDensity(double cos_error, double P, double* inlier) const {
  const double kappa = 1 / (P + options_.bearing_sigma_rad * options_.bearing_sigma_rad);
  const double a = std::log((1 - options_.outlier_prob) * std::sqrt(kappa / kTwoPi)) + kappa * (cos_error - 1);
  if (inlier) *inlier = a;
  // log(e^a + e^u) = max + log1p(e^-|a - u|); past |a - u| = 40 the second term (< 5e-18)
  // is below half an ulp of the max (|u| > 1 for any outlier_prob < 1), so it is left out.
  const double gap = std::abs(a - log_uniform_);
  return std::max(a, log_uniform_) + (gap > 40 ? 0.0 : std::log1p(std::exp(-gap)));
}

void SemanticMcl::InitializeUniform() {
  cloud_.Initialize([this](int i) { SampleFree(i); });
}

void SemanticMcl::InitializeGaussian(double x, double y, double theta, double sxy, double sth) {
  Rng& rng = *cloud_.rng();
  cloud_.Initialize([&](int i) {
    cloud_.x[i] = x + rng.Normal(sxy);
    cloud_.y[i] = y + rng.Normal(sxy);
    cloud_.theta[i] = WrapAngle(theta + rng.Normal(sth));
    cloud_.vx[i] = rng.Normal(options_.initial_speed_sigma_m_s);
    cloud_.vy[i] = rng.Normal(options_.initial_speed_sigma_m_s);
    ResetStates(i);
  });
}

void SemanticMcl::InitializeAround(const std::vector<PoseHypothesis>& hypotheses, double radius_m,
                                   double half_angle_rad, double fraction) {
  Rng& rng = *cloud_.rng();
  cloud_.SeedAround(hypotheses, fraction, [&](int i, const PoseHypothesis& h) {
    const double r = radius_m * std::sqrt(rng.Uniform()), a = rng.Uniform(-kPi, kPi);
    cloud_.x[i] = h.x + r * std::cos(a);
    cloud_.y[i] = h.y + r * std::sin(a);
    cloud_.theta[i] = WrapAngle(h.theta + rng.Uniform(-half_angle_rad, half_angle_rad));
    cloud_.vx[i] = rng.Normal(options_.initial_speed_sigma_m_s);
    cloud_.vy[i] = rng.Normal(options_.initial_speed_sigma_m_s);
    ResetStates(i);
  });
}

void SemanticMcl::PredictImu(const std::vector<ImuSample>& samples, double t_from, double t_to) {
  // Preintegrate in the body frame at t_from: heading change, velocity and position
  // increments (2D, level IMU: the horizontal specific force is the acceleration).
  double dth = 0, t_prev = t_from;
  Eigen::Vector2d dv = Eigen::Vector2d::Zero(), dp = Eigen::Vector2d::Zero();
  for (const ImuSample& s : samples) {
    const double dt = std::clamp(s.t - t_prev, 0.0, 0.05);  // gaps: no extrapolation past 50 ms
    t_prev = s.t;
    if (dt <= 0) continue;
    const double c = std::cos(dth), sn = std::sin(dth);
    const Eigen::Vector2d a(c * s.accel_m_s2.x() - sn * s.accel_m_s2.y(), sn * s.accel_m_s2.x() + c * s.accel_m_s2.y());
    dp += dv * dt + 0.5 * a * dt * dt;
    dv += a * dt;
    dth += s.gyro_rad_s.z() * dt;
  }
  const double T = std::max(t_to - t_from, 0.0);
  const double sg = options_.gyro_noise_rad_sqrt_s * std::sqrt(T);
  const double sv = options_.velocity_noise_m_s_sqrt_s * std::sqrt(T);
  const double sp = options_.position_noise_m_sqrt_s * std::sqrt(T);
  std::vector<double>&x = cloud_.x, &y = cloud_.y, &theta = cloud_.theta, &vx = cloud_.vx, &vy = cloud_.vy;
  // With a bias state the bias comes off the frame's heading change only: within the
  // frame the accelerations are turned by the measured rates (an error of b T, 3 mrad
  // for 0.05 rad/s over a 15 Hz frame).
  const double sb = options_.gyro_bias_walk_rad_s_sqrt_s * std::sqrt(T);
  // Per particle the draws of x, y, vx, vy and theta, then the bias's, in that order.
  const bool bias = gyro_bias_block_ >= 0;
  const int per = bias ? 6 : 5;
  // The headings' cos and sin are those the last update and estimate took (HeadingTrig).
  HeadingTrig& trig = *cloud_.heading_trig();
  trig.Fit(size());
  const auto move = [&](int begin, int end, const double* z) {
    for (int i = begin; i < end; ++i) {
      const double* zi = z + static_cast<size_t>(per) * i;
      const double th = theta[i];
      trig.Take(i, th);
      const double c = trig.c(i), s = trig.s(i);
      x[i] += vx[i] * T + c * dp.x() - s * dp.y() + sp * zi[0];
      y[i] += vy[i] * T + s * dp.x() + c * dp.y() + sp * zi[1];
      vx[i] += c * dv.x() - s * dv.y() + sv * zi[2];
      vy[i] += s * dv.x() + c * dv.y() + sv * zi[3];
      if (!bias) {
        theta[i] = WrapAngle(th + dth + sg * zi[4]);
      } else {
        double& b = *cloud_.block(gyro_bias_block_, i);
        theta[i] = WrapAngle(th + (dth - b * T) + sg * zi[4]);
        b += sb * zi[5];
      }
    }
  };
  ParallelBlocksWithNormals(size(), per, cloud_.rng(), filter_options().threads, move);
  CarryDrift(T);
}

void SemanticMcl::PredictOdometry(const OdomSample& a, const OdomSample& b) {
  SampleOdometryMotion(a, b, filter_options().odometry, cloud_.rng(), &cloud_.x, &cloud_.y, &cloud_.theta,
                       filter_options().threads);
  CarryDrift(b.t - a.t);
}

// log((1 - eps) vM(best) + eps / 2pi) for best = cos(bearing error) in [-1, 1], the von
// Mises density for large kappa being sqrt(kappa / 2pi) exp(kappa (best - 1)). Below
// floor_ it is log(eps / 2pi) to within e^-30 (table_[0] is used there); above, a table
// of kLikelihoodNodes + 1 exact values, interpolated linearly (error < 1e-5 per
// observation at kappa = 400).
void SemanticMcl::BuildLikelihoodTable() {
  const double kappa = 1.0 / (options_.bearing_sigma_rad * options_.bearing_sigma_rad);
  const double eps = options_.outlier_prob;
  const double log_inlier = std::log((1 - eps) * std::sqrt(kappa / kTwoPi));
  log_uniform_ = std::log(eps / kTwoPi);
  auto exact = [&](double best) {
    const double a = log_inlier + kappa * (best - 1);
    return std::max(a, log_uniform_) + std::log1p(std::exp(-std::abs(a - log_uniform_)));
  };
  floor_ = std::max(-1.0, 1 - (log_inlier - log_uniform_ + 30) / kappa);
  table_step_inv_ = kLikelihoodNodes / (1 - floor_);
  table_.resize(kLikelihoodNodes + 2);
  for (int k = 0; k <= kLikelihoodNodes + 1; ++k) table_[k] = exact(floor_ + k / table_step_inv_);
}

int SemanticMcl::CellKey(double x, double y) const {
  // Cells more than one beyond the grid see no object within range: clamp them there.
  const double fx = std::floor((x - grid_x0_) / cell_m_), fy = std::floor((y - grid_y0_) / cell_m_);
  const int gx = static_cast<int>(std::clamp(fx, -2.0, grid_w_ + 1.0));
  const int gy = static_cast<int>(std::clamp(fy, -2.0, grid_h_ + 1.0));
  return (gy + 2) * (grid_w_ + 4) + (gx + 2);
}

// Built twice, for AVX2 machines and for any x86-64, chosen at load time. Both use the
// same IEEE operations (no FMA contraction), so they give the same bits.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx2", "default")))
#endif
void SemanticMcl::ScoreRun(const int* idx, int m, const std::vector<int>& cls, const std::vector<double>& ca,
                           const std::vector<double>& sa, const std::vector<char>& needed, double scale,
                           double* lw) {
  const double r2max = options_.max_range_m * options_.max_range_m;
  const std::vector<double>&x = cloud_.x, &y = cloud_.y;
  const HeadingTrig& trig = *cloud_.heading_trig();  // current: Update took every entry
  // The run's particles share an index cell: its 3 x 3 neighbourhood holds every object
  // within max_range of any of them. Candidates of the observed classes, class by class.
  const int C = static_cast<int>(class_names_.size());
  const int key = CellKey(x[idx[0]], y[idx[0]]);
  const int gx = key % (grid_w_ + 4) - 2, gy = key / (grid_w_ + 4) - 2;
  thread_local std::vector<double> ox, oy, ux, uy;
  thread_local std::vector<int> begin, oid;
  ox.clear(), oy.clear(), oid.clear();
  begin.assign(C + 1, 0);
  for (int c = 0; c < C; ++c) {
    begin[c] = static_cast<int>(ox.size());
    if (!needed[c]) continue;
    for (int cy = std::max(0, gy - 1); cy <= std::min(grid_h_ - 1, gy + 1); ++cy)
      for (int cx = std::max(0, gx - 1); cx <= std::min(grid_w_ - 1, gx + 1); ++cx) {
        const size_t k = static_cast<size_t>(cy * grid_w_ + cx) * C + c;
        ox.insert(ox.end(), sorted_x_.begin() + cell_class_begin_[k], sorted_x_.begin() + cell_class_begin_[k + 1]);
        oy.insert(oy.end(), sorted_y_.begin() + cell_class_begin_[k], sorted_y_.begin() + cell_class_begin_[k + 1]);
        if (!visible_.empty() || options_.box_centre || drift_block_ >= 0)
          oid.insert(oid.end(), sorted_id_.begin() + cell_class_begin_[k], sorted_id_.begin() + cell_class_begin_[k + 1]);
      }
  }
  begin[C] = static_cast<int>(ox.size());
  const int n = begin[C];
  ux.resize(static_cast<size_t>(n) * kBlock);
  uy.resize(static_cast<size_t>(n) * kBlock);
  // kBlock particles at a time, each inner loop over the block (vectorised; a short last
  // block repeats its last particle).
  for (int b = 0; b < m; b += kBlock) {
    double px[kBlock], py[kBlock], ct[kBlock], st[kBlock], sum[kBlock];
    for (int i = 0; i < kBlock; ++i) {
      const int p = idx[std::min(b + i, m - 1)];
      px[i] = x[p], py[i] = y[p], ct[i] = trig.c(p), st[i] = trig.s(p), sum[i] = 0;
    }
    // Unit directions to every candidate (0 when out of range, which scores as a
    // 90-degree error), once for all observations.
    if (options_.box_centre) {  // to the box's centre; on the footprint or hidden: out of range
      int row[kBlock];
      for (int i = 0; i < kBlock; ++i) row[i] = visible_.empty() ? 0 : VisibilityRow(px[i], py[i]) * objects_;
      for (int j = 0; j < n; ++j) {
        double* __restrict vx = &ux[static_cast<size_t>(j) * kBlock];
        double* __restrict vy = &uy[static_cast<size_t>(j) * kBlock];
        const double oxj = ox[j], oyj = oy[j];
        const int id = oid[j];
        const double c = box_cos_[id], s = box_sin_[id], a = box_a_[id], bb = box_b_[id];
        for (int i = 0; i < kBlock; ++i) {
          const double mx = oxj - px[i], my = oyj - py[i];
          const double r2 = mx * mx + my * my;
          double dx, dy;
          const bool inside = BoxCentreDirection(mx, my, c, s, a, bb, &dx, &dy);
          const double keep = ((r2 <= r2max) & !inside) ? 1.0 : 0.0;
          vx[i] = dx * keep;
          vy[i] = dy * keep;
        }
        if (!visible_.empty())
          for (int i = 0; i < kBlock; ++i) {
            const double seen = visible_[row[i] + id] != 0 ? 1.0 : 0.0;
            vx[i] *= seen, vy[i] *= seen;
          }
      }
    } else if (!visible_.empty()) {  // occlusion: a hidden candidate is as one out of range
      int row[kBlock];
      for (int i = 0; i < kBlock; ++i) row[i] = VisibilityRow(px[i], py[i]) * objects_;
      for (int j = 0; j < n; ++j) {
        double* __restrict vx = &ux[static_cast<size_t>(j) * kBlock];
        double* __restrict vy = &uy[static_cast<size_t>(j) * kBlock];
        const double oxj = ox[j], oyj = oy[j];
        const int id = oid[j];
        for (int i = 0; i < kBlock; ++i) {
          const double mx = oxj - px[i], my = oyj - py[i];
          const double r2 = mx * mx + my * my;
          const double inv = 1.0 / std::sqrt(std::max(r2, 1e-12));
          const double keep = ((r2 <= r2max) & (r2 >= 1e-12) & (visible_[row[i] + id] != 0)) ? 1.0 : 0.0;
          vx[i] = mx * inv * keep;
          vy[i] = my * inv * keep;
        }
      }
    } else {
      for (int j = 0; j < n; ++j) {
        double* __restrict vx = &ux[static_cast<size_t>(j) * kBlock];
        double* __restrict vy = &uy[static_cast<size_t>(j) * kBlock];
        const double oxj = ox[j], oyj = oy[j];
        for (int i = 0; i < kBlock; ++i) {
          const double mx = oxj - px[i], my = oyj - py[i];
          const double r2 = mx * mx + my * my;
          // Computed for every lane, then masked: no branch, so it vectorises.
          const double inv = 1.0 / std::sqrt(std::max(r2, 1e-12));
          const double keep = ((r2 <= r2max) & (r2 >= 1e-12)) ? 1.0 : 0.0;
          vx[i] = mx * inv * keep;
          vy[i] = my * inv * keep;
        }
      }
    }
    struct DriftUpdate {
      int lane, id;
      double innovation;  // rad, the bearing's error less the predicted drift
    };
    thread_local std::vector<DriftUpdate> drift_updates;
    drift_updates.clear();
    for (size_t k = 0; k < cls.size(); ++k) {
      // max cos(error) over same-class objects (Eq. 4). Objects outside the
      // neighbourhood are out of range and would score 0: a class with any is floored at 0.
      const int c = cls[k];
      double best[kBlock];
      const double init = c < 0 ? -1.0 : (begin[c + 1] - begin[c] < class_count_[c] ? 0.0 : -1.0);
      if (drift_block_ >= 0) {
        // drift_sigma_rad: per lane, the candidate of least drift-corrected error (its
        // drift from the particle's own Kalman filter), weighed by its predictive density;
        // when that density is an inlier's more than an outlier's, the particle's Kalman
        // update of that object's drift, applied once every bearing of the frame is
        // weighed (all of them against the predicted drifts).
        const double stationary = options_.drift_sigma_rad * options_.drift_sigma_rad;
        for (int i = 0; i < kBlock; ++i) {
          const double* row = cloud_.block(drift_block_, idx[std::min(b + i, m - 1)]);
          const double dxi = ct[i] * ca[k] - st[i] * sa[k], dyi = st[i] * ca[k] + ct[i] * sa[k];
          double cos_best = init, sin_best = 0;
          int id_best = -1;
          if (c >= 0) {
            for (int j = begin[c]; j < begin[c + 1]; ++j) {
              const double vx = ux[static_cast<size_t>(j) * kBlock + i], vy = uy[static_cast<size_t>(j) * kBlock + i];
              if (vx == 0 && vy == 0) {  // out of range or sight: a 90-degree error, as above
                cos_best = std::max(cos_best, 0.0);
                continue;
              }
              const int id = oid[j];
              const double mu = row[id], mu2 = mu * mu;
              // cos and sin of (observed - predicted), then of that less the drift (the
              // drift's cos and sin to fourth and third order: |drift| is a few degrees)
              const double cr = dxi * vx + dyi * vy, sr = vx * dyi - vy * dxi;
              const double cm = 1 - mu2 / 2 * (1 - mu2 / 12), sm = mu * (1 - mu2 / 6);
              const double cos_error = cr * cm + sr * sm;
              if (cos_error > cos_best) cos_best = cos_error, sin_best = sr * cm - cr * sm, id_best = id;
            }
          }
          const double P = id_best >= 0 ? row[objects_ + id_best] : stationary;
          double a;
          sum[i] += DriftLogDensity(cos_best, P, &a);
          if (id_best >= 0 && a > log_uniform_ && b + i < m)
            drift_updates.push_back({i, id_best, std::atan2(sin_best, cos_best)});
        }
        continue;
      }
      for (int i = 0; i < kBlock; ++i) best[i] = init;
      if (c >= 0) {
        double dx[kBlock], dy[kBlock];
        for (int i = 0; i < kBlock; ++i) dx[i] = ct[i] * ca[k] - st[i] * sa[k], dy[i] = st[i] * ca[k] + ct[i] * sa[k];
        for (int j = begin[c]; j < begin[c + 1]; ++j) {
          const double* __restrict vx = &ux[static_cast<size_t>(j) * kBlock];
          const double* __restrict vy = &uy[static_cast<size_t>(j) * kBlock];
          for (int i = 0; i < kBlock; ++i) best[i] = std::max(best[i], dx[i] * vx[i] + dy[i] * vy[i]);
        }
      }
      for (int i = 0; i < kBlock; ++i) {  // branch-free: below the floor t = 0, table_[0]
        const double t = std::max(0.0, (best[i] - floor_) * table_step_inv_);
        const int at = std::min(static_cast<int>(t), kLikelihoodNodes);
        sum[i] += table_[at] + (t - at) * (table_[at + 1] - table_[at]);
      }
    }
    if (options_.detection_prob > 0) {
      // Negative information: every candidate in range (and sight) that no bearing of its
      // class points at within the gate costs log(1 - detection_prob). Candidates of
      // every class are gathered (needed_classes: all).
      const double cos_gate = std::cos(options_.miss_gate_rad), log_miss = std::log1p(-options_.detection_prob);
      for (int c = 0; c < C; ++c) {
        for (int j = begin[c]; j < begin[c + 1]; ++j) {
          const double* __restrict vx = &ux[static_cast<size_t>(j) * kBlock];
          const double* __restrict vy = &uy[static_cast<size_t>(j) * kBlock];
          double best[kBlock];
          for (int i = 0; i < kBlock; ++i) best[i] = -1.0;
          for (size_t k = 0; k < cls.size(); ++k) {
            if (cls[k] != c) continue;
            for (int i = 0; i < kBlock; ++i) {
              const double dx = ct[i] * ca[k] - st[i] * sa[k], dy = st[i] * ca[k] + ct[i] * sa[k];
              best[i] = std::max(best[i], dx * vx[i] + dy * vy[i]);
            }
          }
          for (int i = 0; i < kBlock; ++i) {
            const bool expected = vx[i] * vx[i] + vy[i] * vy[i] > 0.5;  // unit, or 0 when not a candidate
            sum[i] += (expected & (best[i] < cos_gate)) ? log_miss : 0.0;
          }
        }
      }
    }
    const double w2 = options_.bearing_sigma_rad * options_.bearing_sigma_rad;
    for (const DriftUpdate& u : drift_updates) {  // in bearing order: same bits for any thread count
      double* row = cloud_.block(drift_block_, idx[b + u.lane]);
      const double P = row[objects_ + u.id], gain = P / (P + w2);
      row[u.id] += gain * u.innovation;
      row[objects_ + u.id] = (1 - gain) * P;
    }
    for (int i = 0; i < kBlock && b + i < m; ++i) lw[idx[b + i]] = scale * sum[i];
  }
}

void SemanticMcl::Classify(const std::vector<BearingObservation>& z, std::vector<int>* cls, std::vector<double>* ca,
                           std::vector<double>* sa) const {
  cls->resize(z.size()), ca->resize(z.size()), sa->resize(z.size());
  for (size_t k = 0; k < z.size(); ++k) {
    auto it = std::find(class_names_.begin(), class_names_.end(), z[k].class_name);
    (*cls)[k] = it == class_names_.end() ? -1 : static_cast<int>(it - class_names_.begin());
    (*ca)[k] = std::cos(z[k].bearing_rad);
    (*sa)[k] = std::sin(z[k].bearing_rad);
  }
}

double SemanticMcl::TableLogLikelihood(double best) const {
  const double t = std::max(0.0, (best - floor_) * table_step_inv_);
  const int at = std::min(static_cast<int>(t), kLikelihoodNodes);
  return table_[at] + (t - at) * (table_[at + 1] - table_[at]);
}

bool SemanticMcl::CandidateDirection(int c, size_t j, double x, double y, const uint8_t* seen, double* vx,
                                     double* vy) const {
  const double r2max = options_.max_range_m * options_.max_range_m;
  const double mx = obj_x_[c][j] - x, my = obj_y_[c][j] - y;
  const double r2 = mx * mx + my * my;
  const bool sight = !seen || seen[class_offset_[c] + j] != 0;
  if (options_.box_centre) {
    const size_t id = class_offset_[c] + j;
    const bool inside = BoxCentreDirection(mx, my, box_cos_[id], box_sin_[id], box_a_[id], box_b_[id], vx, vy);
    return (r2 <= r2max) & !inside & sight;
  }
  const double inv = 1.0 / std::sqrt(std::max(r2, 1e-12));
  *vx = mx * inv, *vy = my * inv;
  return (r2 <= r2max) & (r2 >= 1e-12) & sight;
}

double SemanticMcl::BestCosine(int c, double dx, double dy, double x, double y) const {
  if (c < 0) return -1.0;
  double best = -1.0;
  const uint8_t* seen = visible_.empty() ? nullptr : &visible_[static_cast<size_t>(VisibilityRow(x, y)) * objects_];
  for (size_t j = 0; j < obj_x_[c].size(); ++j) {
    double vx, vy;
    // Out of range (or hidden): a 90-degree error.
    const double keep = CandidateDirection(c, j, x, y, seen, &vx, &vy) ? 1.0 : 0.0;
    best = std::max(best, dx * (vx * keep) + dy * (vy * keep));
  }
  return best;
}

double SemanticMcl::MissedLogLikelihood(const std::vector<int>& cls, const std::vector<double>& ca,
                                        const std::vector<double>& sa, double x, double y, double ct,
                                        double st) const {
  // ScoreRun's negative information, object by object (the same products and tests).
  const double cos_gate = std::cos(options_.miss_gate_rad), log_miss = std::log1p(-options_.detection_prob);
  const uint8_t* seen = visible_.empty() ? nullptr : &visible_[static_cast<size_t>(VisibilityRow(x, y)) * objects_];
  double sum = 0;
  for (size_t c = 0; c < obj_x_.size(); ++c) {
    for (size_t j = 0; j < obj_x_[c].size(); ++j) {
      double vx, vy;
      if (!CandidateDirection(static_cast<int>(c), j, x, y, seen, &vx, &vy)) continue;
      double best = -1.0;
      for (size_t k = 0; k < cls.size(); ++k) {
        if (cls[k] != static_cast<int>(c)) continue;
        const double dx = ct * ca[k] - st * sa[k], dy = st * ca[k] + ct * sa[k];
        best = std::max(best, dx * vx + dy * vy);
      }
      if (best < cos_gate) sum += log_miss;
    }
  }
  return sum;
}

double SemanticMcl::LogLikelihood(const std::vector<BearingObservation>& z, double x, double y, double theta) const {
  std::vector<int> cls;
  std::vector<double> ca, sa;
  Classify(z, &cls, &ca, &sa);
  const double ct = std::cos(theta), st = std::sin(theta);
  double sum = 0;
  for (size_t k = 0; k < z.size(); ++k) {
    const double best = BestCosine(cls[k], ct * ca[k] - st * sa[k], st * ca[k] + ct * sa[k], x, y);
    sum += drift_block_ >= 0 ? DriftLogDensity(best, options_.drift_sigma_rad * options_.drift_sigma_rad)
                             : TableLogLikelihood(best);
  }
  if (options_.detection_prob > 0) sum += MissedLogLikelihood(cls, ca, sa, x, y, ct, st);
  const double scale = options_.fusion == Fusion::kProduct ? 1.0 : options_.smoothing_lambda / z.size();
  return scale * sum;
}

bool SemanticMcl::Update(const std::vector<BearingObservation>& z) {
  if (z.empty()) return false;
  std::vector<int> cls;
  std::vector<double> ca, sa;
  Classify(z, &cls, &ca, &sa);
  // The candidates of the observed classes; with negative information, of every class.
  std::vector<char> needed(class_names_.size(), options_.detection_prob > 0 ? 1 : 0);
  for (int c : cls)
    if (c >= 0) needed[c] = 1;
  const double scale = options_.fusion == Fusion::kProduct ? 1.0 : options_.smoothing_lambda / z.size();
  std::vector<double>& lw = log_weights_;  // reused: no allocation once grown
  lw.resize(size());  // the cloud's size changes (initial_particles, KLD)
  // Particles ordered by index cell (counting sort), scored run by run of one cell.
  const int n = size();
  const int keys = (grid_w_ + 4) * (grid_h_ + 4);
  key_begin_.assign(keys + 1, 0);
  particle_key_.resize(n);
  order_.resize(n);
  const int threads = filter_options().threads;
  HeadingTrig& trig = *cloud_.heading_trig();  // ScoreRun's headings, which the estimate reads next
  trig.Fit(n);
  ParallelBlocks(n, threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      particle_key_[i] = CellKey(cloud_.x[i], cloud_.y[i]);
      trig.Take(i, cloud_.theta[i]);
    }
  });
  for (int i = 0; i < n; ++i) ++key_begin_[particle_key_[i] + 1];
  for (int k = 0; k < keys; ++k) key_begin_[k + 1] += key_begin_[k];
  for (int i = 0; i < n; ++i) order_[key_begin_[particle_key_[i]]++] = i;
  ParallelBlocks(n, threads, [&](int begin, int end) {
    for (int r = begin; r < end;) {
      int e = r + 1;
      while (e < end && particle_key_[order_[e]] == particle_key_[order_[r]]) ++e;
      ScoreRun(&order_[r], e - r, cls, ca, sa, needed, scale, lw.data());
      r = e;
    }
  });
  // Per particle (in parallel): its average per-observation likelihood relative to a
  // uniform bearing, for augmented MCL; summed in particle order below, so the result is
  // the same for any thread count.
  mean_terms_.resize(n);
  const bool augmented = filter_options().alpha_fast > 0;
  const std::vector<double>& w = cloud_.w;
  ParallelBlocks(n, threads, [&](int begin, int end) {
    for (int i = begin; i < end; ++i)
      mean_terms_[i] = augmented ? w[i] * std::exp(lw[i] / (scale * z.size()) + std::log(kTwoPi)) : 0.0;
  });
  double mean_like = 0;
  for (int i = 0; i < n; ++i) mean_like += mean_terms_[i];
  mean_bearing_likelihood_ = mean_like;
  cloud_.MultiplyWeights(lw, mean_like);
  return true;
}

bool SemanticMcl::ResampleIfNeeded() {
  return cloud_.ResampleIfNeeded([this](int i) { SampleFree(i); });
}

PoseEstimate SemanticMcl::Estimate() const { return cloud_.Estimate(); }

PoseEstimate SemanticMcl::EstimateNear(const PoseEstimate& previous) const { return cloud_.EstimateNear(previous); }

}  // namespace semloc
