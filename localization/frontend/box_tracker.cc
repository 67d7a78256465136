#include "localization/frontend/box_tracker.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/error.h"

namespace semloc {

double WrapPixels(double d, int width) { return PositiveFmod(d + width / 2.0, width) - width / 2.0; }

bool InsideBox(const Detection& box, double u, double v, int width) {
  return std::abs(WrapPixels(u - box.u, width)) <= box.w / 2 && std::abs(v - box.v) <= box.h / 2;
}

bool TrackerOptions::IsValid(std::string* error) const {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(max_center_distance_px)) return ViolatedConstraint(error, "tracker", "max_center_distance_px > 0");
  if (!(max_size_ratio >= 1) || !std::isfinite(max_size_ratio)) {
    return ViolatedConstraint(error, "tracker", "max_size_ratio >= 1");
  }
  if (max_missed_frames < 0) return ViolatedConstraint(error, "tracker", "max_missed_frames >= 0");
  if (min_track_length < 1) return ViolatedConstraint(error, "tracker", "min_track_length >= 1");
  if (!positive(center_sigma_px)) return ViolatedConstraint(error, "tracker", "center_sigma_px > 0");
  if (!positive(velocity_sigma_px_s)) return ViolatedConstraint(error, "tracker", "velocity_sigma_px_s > 0");
  if (!positive(accel_sigma_px_s2)) return ViolatedConstraint(error, "tracker", "accel_sigma_px_s2 > 0");
  return true;
}

BoxTracker::BoxTracker(const EquirectCamera& camera, const TrackerOptions& options)
    : camera_(camera), options_(CheckedOptions(options)) {}

void BoxTracker::Predict(Track* tr, double dt) const {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  const double q = options_.accel_sigma_px_s2 * options_.accel_sigma_px_s2;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 2; ++i) {
    Q(i, i) = q * dt * dt * dt / 3;
    Q(i, i + 2) = Q(i + 2, i) = q * dt * dt / 2;
    Q(i + 2, i + 2) = q * dt;
  }
  tr->x = F * tr->x;
  tr->x[0] = std::fmod(tr->x[0] + camera_.width, camera_.width);
  tr->P = F * tr->P * F.transpose() + Q;
}

void BoxTracker::Step(double t, const std::vector<Detection>& dets,
                      const std::vector<std::optional<Eigen::Vector2d>>& velocities) {
  const double dt = started_ ? std::max(t - last_t_, 0.0) : 0.0;
  started_ = true;
  last_t_ = t;
  for (Track& tr : tracks_) {
    Predict(&tr, dt);
    tr.updated = false;
  }
  // Greedy association by centre distance under the seed's three conditions.
  const double scale = camera_.width / 1920.0;
  struct Pair {
    double d;
    int det, track;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < dets.size(); ++i) {
    for (size_t j = 0; j < tracks_.size(); ++j) {
      const Track& tr = tracks_[j];
      if (tr.class_name != dets[i].class_name) continue;  // (3) same label
      const double du = WrapPixels(dets[i].u - tr.x[0], camera_.width), dv = dets[i].v - tr.x[1];
      const double d = std::hypot(du, dv);
      if (d > options_.max_center_distance_px * scale) continue;  // (1) centres close
      const double rw = dets[i].w / tr.w, rh = dets[i].h / tr.h;
      const double r = options_.max_size_ratio;
      if (rw > r || rw < 1 / r || rh > r || rh < 1 / r) continue;  // (2) sizes almost equal
      pairs.push_back({d, static_cast<int>(i), static_cast<int>(j)});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.d != b.d ? a.d < b.d : (a.det != b.det ? a.det < b.det : a.track < b.track);
  });
  std::vector<char> det_used(dets.size(), 0), track_used(tracks_.size(), 0);
  const double rc = options_.center_sigma_px * options_.center_sigma_px * scale * scale;
  const double rv = options_.velocity_sigma_px_s * options_.velocity_sigma_px_s * scale * scale;
  for (const Pair& p : pairs) {
    if (det_used[p.det] || track_used[p.track]) continue;
    det_used[p.det] = track_used[p.track] = 1;
    Track& tr = tracks_[p.track];
    const Detection& d = dets[p.det];
    // Position update: H = [I 0].
    {
      const Eigen::Vector2d innov(WrapPixels(d.u - tr.x[0], camera_.width), d.v - tr.x[1]);
      const Eigen::Matrix2d S = tr.P.topLeftCorner<2, 2>() + rc * Eigen::Matrix2d::Identity();
      const Eigen::Matrix<double, 4, 2> K = tr.P.leftCols<2>() * S.inverse();
      tr.x += K * innov;
      tr.P = (Eigen::Matrix4d::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * tr.P;
    }
    if (velocities[p.det]) {  // velocity update: H = [0 I]
      const Eigen::Vector2d innov = *velocities[p.det] - tr.x.tail<2>();
      const Eigen::Matrix2d S = tr.P.bottomRightCorner<2, 2>() + rv * Eigen::Matrix2d::Identity();
      const Eigen::Matrix<double, 4, 2> K = tr.P.rightCols<2>() * S.inverse();
      tr.x += K * innov;
      Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
      H(0, 2) = H(1, 3) = 1;
      tr.P = (Eigen::Matrix4d::Identity() - K * H) * tr.P;
    }
    tr.x[0] = std::fmod(tr.x[0] + camera_.width, camera_.width);
    tr.w = 0.7 * tr.w + 0.3 * d.w;
    tr.h = 0.7 * tr.h + 0.3 * d.h;
    ++tr.length;
    tr.missed = 0;
    tr.updated = true;
  }
  for (size_t j = 0; j < tracks_.size(); ++j)
    if (!track_used[j]) ++tracks_[j].missed;
  std::erase_if(tracks_, [&](const Track& tr) { return tr.missed > options_.max_missed_frames; });
  for (size_t i = 0; i < dets.size(); ++i) {  // births
    if (det_used[i]) continue;
    Track tr;
    tr.id = next_id_++;
    tr.class_name = dets[i].class_name;
    tr.x = {dets[i].u, dets[i].v, 0, 0};
    if (velocities[i]) tr.x.tail<2>() = *velocities[i];
    tr.P = Eigen::Vector4d(rc, rc, velocities[i] ? rv : 200.0 * 200.0 * scale * scale,
                           velocities[i] ? rv : 200.0 * 200.0 * scale * scale)
               .asDiagonal();
    tr.w = dets[i].w;
    tr.h = dets[i].h;
    tr.length = 1;
    tr.updated = true;
    tracks_.push_back(std::move(tr));
  }
}

std::vector<const Track*> BoxTracker::Confirmed() const {
  std::vector<const Track*> out;
  for (const Track& tr : tracks_)
    if (tr.updated && tr.length >= options_.min_track_length) out.push_back(&tr);
  return out;
}

}  // namespace semloc
