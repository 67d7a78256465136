#include "sim/sensors/feature_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace semloc::sim {
namespace {
constexpr double kMarginM = 0.02;  // rays stop this short of the point
}

std::vector<FeaturePoint> GenerateFeaturePoints(const FloorPlan& plan, const FeatureSpec& spec, uint64_t run_seed) {
  Rng rng(run_seed, "feature_points");
  std::vector<FeaturePoint> out;
  int64_t next_id = 0;
  for (size_t k = 0; k < plan.objects.size(); ++k) {
    const MapObject& o = plan.objects[k];
    const auto c = CollisionWorld::Corners(o);
    // faces: origin corner, two edge corners; normal from the box centre outwards
    struct Face {
      int o, a, b;
    };
    static constexpr Face kFaces[5] = {{4, 5, 6}, {0, 1, 4}, {2, 3, 6}, {0, 2, 4}, {1, 3, 5}};
    double areas[5], total = 0;
    for (int f = 0; f < 5; ++f) {
      areas[f] = (c[kFaces[f].a] - c[kFaces[f].o]).norm() * (c[kFaces[f].b] - c[kFaces[f].o]).norm();
      total += areas[f];
    }
    const int n = std::min(spec.max_per_object, static_cast<int>(std::lround(spec.object_density_per_m2 * total)));
    const Eigen::Vector3d centre(o.x, o.y, o.z + o.size.z() / 2);
    for (int i = 0; i < n; ++i) {
      double pick = rng.Uniform(0, total);
      int f = 0;
      while (f < 4 && pick > areas[f]) pick -= areas[f++];
      const Face& face = kFaces[f];
      const Eigen::Vector3d ea = c[face.a] - c[face.o], eb = c[face.b] - c[face.o];
      const Eigen::Vector3d p = c[face.o] + rng.Uniform(0.05, 0.95) * ea + rng.Uniform(0.05, 0.95) * eb;
      Eigen::Vector3d normal = ea.cross(eb).normalized();
      if (normal.dot(p - centre) < 0) normal = -normal;
      out.push_back({next_id++, p, normal, static_cast<int>(k)});
    }
  }
  for (const Wall& w : plan.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      const Eigen::Vector2d a = w.points[i], b = w.points[i + 1];
      const double len = (b - a).norm();
      if (len < 1e-9) continue;
      const Eigen::Vector2d dir = (b - a) / len;
      const int n = static_cast<int>(std::lround(spec.wall_density_per_m2 * len * w.height_m));
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector2d q = a + rng.Uniform(0, len) * dir;
        const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
        const Eigen::Vector3d normal(-dir.y() * side, dir.x() * side, 0);
        const Eigen::Vector3d p(q.x(), q.y(), rng.Uniform(0.05, 0.95) * w.height_m);
        out.push_back({next_id++, p + 1e-3 * normal, normal, CollisionWorld::kWall});
      }
    }
  }
  return out;
}

FeatureCamera::FeatureCamera(const FeatureSpec& spec, const EquirectCamera& camera, std::vector<FeaturePoint> points,
                             uint64_t run_seed)
    : spec_(spec), camera_(camera), points_(std::move(points)), rng_(run_seed, "features") {}

std::vector<FeatureObservation> FeatureCamera::Observe(const CollisionWorld& world, const Eigen::Vector3d& cam,
                                                       double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  std::vector<FeatureObservation> out;
  for (const FeaturePoint& fp : points_) {
    const Eigen::Vector3d d = fp.position - cam;
    const double dist = d.norm();
    if (dist > spec_.max_range_m || dist < 0.1) continue;
    if (fp.normal.dot(-d) <= 0.05 * dist) continue;  // back-facing or grazing
    const int ignore = fp.owner == CollisionWorld::kWall ? CollisionWorld::kIgnoreNone : fp.owner;
    if (!world.LineOfSight(cam, cam + d * ((dist - kMarginM) / dist), ignore)) continue;
    const Eigen::Vector3d in_camera(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    Eigen::Vector2d px = camera_.PixelFromDirection(in_camera);
    px.x() += rng_.Normal(spec_.pixel_noise_px);
    px.y() += rng_.Normal(spec_.pixel_noise_px);
    px.x() = std::fmod(px.x() + camera_.width, camera_.width);
    px.y() = std::clamp(px.y(), 0.0, static_cast<double>(camera_.height));
    FeatureObservation o;
    o.id = fp.id;
    o.u = px.x();
    o.v = px.y();
    o.bearing = camera_.DirectionFromPixel(o.u, o.v);
    out.push_back(o);
  }
  // Wrong correspondences: relabel with an id seen before but not now.
  std::vector<int64_t> now;
  now.reserve(out.size());
  for (const FeatureObservation& o : out) now.push_back(o.id);
  std::vector<int64_t> gone;  // previous \ now, both sorted by construction
  std::set_difference(previous_ids_.begin(), previous_ids_.end(), now.begin(), now.end(), std::back_inserter(gone));
  for (FeatureObservation& o : out) {
    const bool was_seen = std::binary_search(previous_ids_.begin(), previous_ids_.end(), o.id);
    const double u = rng_.Uniform();
    if (!was_seen || gone.empty() || u >= spec_.outlier_fraction) continue;
    const int k = rng_.UniformInt(static_cast<int>(gone.size()));
    o.id = gone[k];
    gone.erase(gone.begin() + k);
  }
  previous_ids_ = std::move(now);
  std::sort(out.begin(), out.end(), [](const FeatureObservation& a, const FeatureObservation& b) { return a.id < b.id; });
  return out;
}

}  // namespace semloc::sim
