#include "sim/world/segment_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sim/world/collision_world.h"

namespace semloc::sim {
namespace {
double Cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

// LineOfSight's margin for a surface of triangles at most `width` x `height`: Bullet takes a
// hit up to 1e-4 of a triangle's size (from an edge to the opposite vertex) beyond that
// edge; twice that, and kSightMarginM for the float error of both casters.
double SightMargin(double width, double height) {
  return SegmentGrid::kSightMarginM + 2e-4 * std::max(std::abs(width), std::abs(height));
}
}  // namespace

SegmentGrid::SegmentGrid(const FloorPlan& plan, int wall_owner) : wall_owner_(wall_owner) {
  for (const Wall& w : plan.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      const Eigen::Vector2d& p = w.points[i];
      const Eigen::Vector2d& q = w.points[i + 1];
      if ((p - q).norm() < 1e-9) continue;  // as CollisionWorld skips it
      segments_.push_back({p, q - p, 0.0, w.height_m, wall_owner, SightMargin((q - p).norm(), w.height_m),
                           (q - p).norm()});
    }
  }
  for (size_t k = 0; k < plan.objects.size(); ++k) {
    const auto c = CollisionWorld::Corners(plan.objects[k]);  // 0..3: the footprint, at the box's bottom
    const double z_lo = plan.objects[k].z, z_hi = plan.objects[k].z + plan.objects[k].size.z();
    static constexpr int kLoop[5] = {0, 1, 3, 2, 0};
    // Every triangle of the box is at most its largest dimension across.
    const double margin = SightMargin(plan.objects[k].size.cwiseAbs().maxCoeff(), 0);
    Footprint f;
    double area = 0;  // twice the signed area: > 0 when the corners run counter-clockwise
    for (int i = 0; i < 4; ++i) area += Cross(c[kLoop[i]].head<2>(), c[kLoop[i + 1]].head<2>());
    f.lo = f.hi = c[0].head<2>();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = c[kLoop[i]].head<2>(), e = c[kLoop[i + 1]].head<2>() - a;
      const double len = e.norm();
      f.normal[i] = len > 0 ? Eigen::Vector2d((area > 0 ? -1 : 1) * e.y() / len, (area > 0 ? 1 : -1) * e.x() / len)
                            : Eigen::Vector2d::Zero();
      f.offset[i] = f.normal[i].dot(a);
      f.lo = f.lo.cwiseMin(a), f.hi = f.hi.cwiseMax(a);
    }
    f.owner = static_cast<int>(k);
    f.margin = margin;
    footprints_.push_back(f);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d a = c[kLoop[i]].head<2>(), b = c[kLoop[i + 1]].head<2>();
      if ((a - b).norm() < 1e-12) continue;
      segments_.push_back({a, b - a, z_lo, z_hi, static_cast<int>(k), margin, (b - a).norm()});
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
  // The cells a box [lo, hi] overlaps, by pad more on each side.
  auto cell_range = [&](Eigen::Vector2d lo_box, Eigen::Vector2d hi_box, double pad_m, int* x0, int* x1, int* y0,
                        int* y1) {
    lo_box -= origin_, hi_box -= origin_;
    *x0 = std::clamp(static_cast<int>(std::floor((lo_box.x() - pad_m) / cell_)), 0, nx_ - 1);
    *x1 = std::clamp(static_cast<int>(std::floor((hi_box.x() + pad_m) / cell_)), 0, nx_ - 1);
    *y0 = std::clamp(static_cast<int>(std::floor((lo_box.y() - pad_m) / cell_)), 0, ny_ - 1);
    *y1 = std::clamp(static_cast<int>(std::floor((hi_box.y() + pad_m) / cell_)), 0, ny_ - 1);
  };
  // Compressed rows: cell c's items are (*items)[(*start)[c] .. (*start)[c + 1]).
  auto bin = [&](size_t n, auto range_of, std::vector<int>* start, std::vector<int>* items) {
    start->assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {  // count, then fill
      std::vector<int> fill(pass ? start->begin() : start->end(), start->end());
      if (pass) items->resize(start->back());
      for (size_t i = 0; i < n; ++i) {
        int x0, x1, y0, y1;
        range_of(i, &x0, &x1, &y0, &y1);
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const size_t c = static_cast<size_t>(y) * nx_ + x;
            if (pass) {
              (*items)[fill[c]++] = static_cast<int>(i);
            } else {
              ++(*start)[c + 1];
            }
          }
      }
      if (!pass)
        for (size_t c = 1; c < start->size(); ++c) (*start)[c] += (*start)[c - 1];
    }
  };
  bin(segments_.size(), [&](size_t i, int* x0, int* x1, int* y0, int* y1) {
    const Segment& sg = segments_[i];
    cell_range(sg.a.cwiseMin(sg.a + sg.e), sg.a.cwiseMax(sg.a + sg.e), pad, x0, x1, y0, y1);
  }, &cell_start_, &items_);
  bin(footprints_.size(), [&](size_t i, int* x0, int* x1, int* y0, int* y1) {
    const Footprint& f = footprints_[i];
    cell_range(f.lo, f.hi, pad + 2 * f.margin, x0, x1, y0, y1);
  }, &footprint_start_, &footprint_items_);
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

template <class Visit>
void SegmentGrid::Walk(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double length, Visit visit) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Clip the ray to the grid's box.
  double t0 = 0, t1 = length;
  const Eigen::Vector2d box_hi = origin_ + cell_ * Eigen::Vector2d(nx_, ny_);
  for (int k = 0; k < 2; ++k) {
    if (dir[k] == 0) {
      if (from[k] < origin_[k] || from[k] > box_hi[k]) return;
      continue;
    }
    double ta = (origin_[k] - from[k]) / dir[k], tb = (box_hi[k] - from[k]) / dir[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return;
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
    const double exit = std::min(t_x, t_y);
    if (!visit(iy * nx_ + ix, exit) || exit > t1) break;
    if (t_x < t_y) {
      ix += step_x, t_x += dt_x;
      if (ix < 0 || ix >= nx_) break;
    } else {
      iy += step_y, t_y += dt_y;
      if (iy < 0 || iy >= ny_) break;
    }
  }
}

SegmentGrid::Hit SegmentGrid::Cast(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double height,
                                   double length, int ignore_owner) const {
  Hit best;
  if (segments_.empty()) return best;
  Walk(from, dir, length, [&](int cell, double exit) {
    TestCell(cell, from, dir, height, length, ignore_owner, &best);
    return !(best.hit && best.distance <= exit);
  });
  return best;
}

bool SegmentGrid::NearFootprint(const Eigen::Vector2d& p, int ignore_owner) const {
  const double fx = std::floor((p.x() - origin_.x()) / cell_), fy = std::floor((p.y() - origin_.y()) / cell_);
  if (!(fx >= 0 && fx < nx_ && fy >= 0 && fy < ny_)) return false;  // the footprints are inside the grid, padded
  const int cell = static_cast<int>(fy) * nx_ + static_cast<int>(fx);
  for (int k = footprint_start_[cell]; k < footprint_start_[cell + 1]; ++k) {
    const Footprint& f = footprints_[footprint_items_[k]];
    if (f.owner == ignore_owner) continue;
    bool near = true;  // within the margin inside every edge's line (an edge of no length: of none)
    for (int i = 0; i < 4 && near; ++i) near = f.normal[i].dot(p) - f.offset[i] > -f.margin;
    if (near) return true;
  }
  return false;
}

SegmentGrid::Sight SegmentGrid::LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                            int ignore_owner) const {
  if (segments_.empty()) return Sight::kClear;
  const Eigen::Vector3d d = to - from;
  const Eigen::Vector2d from2 = from.head<2>();
  const double length = d.head<2>().norm();
  if (!(length > 4 * kSightMarginM) || !std::isfinite(length) || !std::isfinite(d.z())) return Sight::kUndecided;
  if (NearFootprint(from2, ignore_owner) || NearFootprint(to.head<2>(), ignore_owner)) return Sight::kUndecided;
  const Eigen::Vector2d dir = d.head<2>() / length;
  // Metres of height per metre along the ground: a crossing this much higher per metre of
  // margin stays clear of a lid's edge beside the side it crosses.
  const double slope = std::abs(d.z()) / length;
  // The objects crossed clear of their sides: above (bit 1) or below (bit 2) them.
  // Crossed both ways, the segment went through the lid and the floor.
  struct Passed {
    int owner;
    int sides;
  };
  std::array<Passed, 16> passed;
  int n_passed = 0;
  bool undecided = false, blocked = false;
  Walk(from2, dir, length, [&](int cell, double) {
    for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
      const Segment& s = segments_[items_[k]];
      if (s.owner == ignore_owner) continue;
      const double m = s.margin;
      const double e_len = s.length;
      const Eigen::Vector2d w = s.a - from2;
      const double denom = Cross(dir, s.e);
      if (std::abs(denom) < 1e-9 * e_len) {  // (near-)parallel: undecided when it runs close
        if (std::abs(Cross(w, dir)) < m || std::abs(Cross(w + s.e, dir)) < m) undecided = true;
        continue;
      }
      const double t = Cross(w, s.e) / denom;          // along the ground track, m
      const double u = Cross(w, dir) / denom * e_len;  // along the segment, m
      if (t < -m || t > length + m || u < -m || u > e_len + m) continue;  // clear of it
      if (t < m || t > length - m || u < m || u > e_len - m) {
        undecided = true;
        continue;
      }
      const double z = from.z() + d.z() * (t / length);
      const double mz = m * (1 + slope);
      if (z > s.z_lo + mz && z < s.z_hi - mz) {
        blocked = true;
        return false;
      }
      if (z > s.z_lo - mz && z < s.z_hi + mz) {
        undecided = true;
        continue;
      }
      if (s.owner == wall_owner_) continue;  // over or under a wall: walls have no lid
      const int side = z > s.z_hi ? 1 : 2;
      int i = 0;
      while (i < n_passed && passed[i].owner != s.owner) ++i;
      if (i == n_passed) {
        if (n_passed == static_cast<int>(passed.size())) {
          undecided = true;
          continue;
        }
        passed[n_passed++] = {s.owner, 0};
      }
      passed[i].sides |= side;
      if (passed[i].sides == 3) undecided = true;
    }
    return true;
  });
  if (blocked) return Sight::kBlocked;
  return undecided ? Sight::kUndecided : Sight::kClear;
}

}  // namespace semloc::sim
