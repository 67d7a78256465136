#include "sim/world/segment_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/world/collision_world.h"

namespace semloc::sim {
namespace {
double Cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }
}  // namespace

SegmentGrid::SegmentGrid(const FloorPlan& plan, int wall_owner) {
  for (const Wall& w : plan.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      const Eigen::Vector2d& p = w.points[i];
      const Eigen::Vector2d& q = w.points[i + 1];
      if ((p - q).norm() < 1e-9) continue;  // as CollisionWorld skips it
      segments_.push_back({p, q - p, 0.0, w.height_m, wall_owner});
    }
  }
  for (size_t k = 0; k < plan.objects.size(); ++k) {
    const auto c = CollisionWorld::Corners(plan.objects[k]);  // 0..3: the footprint, at the box's bottom
    const double z_lo = plan.objects[k].z, z_hi = plan.objects[k].z + plan.objects[k].size.z();
    static constexpr int kLoop[5] = {0, 1, 3, 2, 0};
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = c[kLoop[i]].head<2>(), b = c[kLoop[i + 1]].head<2>();
      if ((a - b).norm() < 1e-12) continue;
      segments_.push_back({a, b - a, z_lo, z_hi, static_cast<int>(k)});
    }
  }
  if (segments_.empty()) return;
  Eigen::Vector2d lo = segments_[0].a, hi = segments_[0].a;
  for (const Segment& s : segments_) {
    lo = lo.cwiseMin(s.a).cwiseMin(s.a + s.e);
    hi = hi.cwiseMax(s.a).cwiseMax(s.a + s.e);
  }
  const Eigen::Vector2d extent = hi - lo;
  const double span = extent.maxCoeff();
  // About one cell per segment, at most 1024 along the longer side.
  cell_ = std::max(std::sqrt(extent.x() * extent.y() / static_cast<double>(segments_.size())), span / 1024);
  if (!(cell_ > 0)) cell_ = 1;
  // A segment within pad of a cell's border is binned on both sides, so that rounding in
  // the traversal cannot pass it by.
  const double pad = 1e-9 * (1 + span);
  origin_ = lo - Eigen::Vector2d::Constant(2 * pad);
  nx_ = static_cast<int>((extent.x() + 4 * pad) / cell_) + 1;
  ny_ = static_cast<int>((extent.y() + 4 * pad) / cell_) + 1;
  auto cell_range = [&](const Segment& s, int* x0, int* x1, int* y0, int* y1) {
    const Eigen::Vector2d a = s.a.cwiseMin(s.a + s.e) - origin_, b = s.a.cwiseMax(s.a + s.e) - origin_;
    *x0 = std::clamp(static_cast<int>(std::floor((a.x() - pad) / cell_)), 0, nx_ - 1);
    *x1 = std::clamp(static_cast<int>(std::floor((b.x() + pad) / cell_)), 0, nx_ - 1);
    *y0 = std::clamp(static_cast<int>(std::floor((a.y() - pad) / cell_)), 0, ny_ - 1);
    *y1 = std::clamp(static_cast<int>(std::floor((b.y() + pad) / cell_)), 0, ny_ - 1);
  };
  cell_start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {  // count, then fill (compressed rows)
    std::vector<int> fill(pass ? cell_start_.begin() : cell_start_.end(), cell_start_.end());
    if (pass) items_.resize(cell_start_.back());
    for (size_t i = 0; i < segments_.size(); ++i) {
      int x0, x1, y0, y1;
      cell_range(segments_[i], &x0, &x1, &y0, &y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const size_t c = static_cast<size_t>(y) * nx_ + x;
          if (pass) {
            items_[fill[c]++] = static_cast<int>(i);
          } else {
            ++cell_start_[c + 1];
          }
        }
    }
    if (!pass)
      for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  }
}

void SegmentGrid::TestCell(int cell, const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double height,
                           double length, int ignore_owner, Hit* best) const {
  for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
    const Segment& s = segments_[items_[k]];
    if (height < s.z_lo || height > s.z_hi || s.owner == ignore_owner) continue;
    const double denom = Cross(dir, s.e);
    if (denom == 0) continue;  // parallel: Bullet ignores a coplanar ray as well
    const Eigen::Vector2d w = s.a - from;
    const double t = Cross(w, s.e) / denom;
    const double u = Cross(w, dir) / denom;
    if (u < 0 || u > 1 || t < 0 || t >= length || (best->hit && t >= best->distance)) continue;
    const double len = s.e.norm();
    Eigen::Vector2d n(-s.e.y() / len, s.e.x() / len);
    if (n.dot(dir) > 0) n = -n;
    *best = {true, t, s.owner, n, std::min(u, 1 - u) * len};
  }
}

SegmentGrid::Hit SegmentGrid::Cast(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double height,
                                   double length, int ignore_owner) const {
  Hit best;
  if (segments_.empty()) return best;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Clip the ray to the grid's box.
  double t0 = 0, t1 = length;
  const Eigen::Vector2d box_hi = origin_ + cell_ * Eigen::Vector2d(nx_, ny_);
  for (int k = 0; k < 2; ++k) {
    if (dir[k] == 0) {
      if (from[k] < origin_[k] || from[k] > box_hi[k]) return best;
      continue;
    }
    double ta = (origin_[k] - from[k]) / dir[k], tb = (box_hi[k] - from[k]) / dir[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return best;
  const Eigen::Vector2d p = from + t0 * dir - origin_;
  int ix = std::clamp(static_cast<int>(std::floor(p.x() / cell_)), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor(p.y() / cell_)), 0, ny_ - 1);
  const int step_x = dir.x() > 0 ? 1 : -1, step_y = dir.y() > 0 ? 1 : -1;
  const Eigen::Vector2d rel = from - origin_;
  auto next_border = [&](int i, int step, int k) {
    if (dir[k] == 0) return kInf;
    return ((i + (step > 0 ? 1 : 0)) * cell_ - rel[k]) / dir[k];
  };
  double t_x = next_border(ix, step_x, 0), t_y = next_border(iy, step_y, 1);
  const double dt_x = dir.x() == 0 ? kInf : cell_ / std::abs(dir.x());
  const double dt_y = dir.y() == 0 ? kInf : cell_ / std::abs(dir.y());
  while (true) {
    TestCell(iy * nx_ + ix, from, dir, height, length, ignore_owner, &best);
    const double exit = std::min(t_x, t_y);
    if ((best.hit && best.distance <= exit) || exit > t1) break;
    if (t_x < t_y) {
      ix += step_x, t_x += dt_x;
      if (ix < 0 || ix >= nx_) break;
    } else {
      iy += step_y, t_y += dt_y;
      if (iy < 0 || iy >= ny_) break;
    }
  }
  return best;
}

}  // namespace semloc::sim
