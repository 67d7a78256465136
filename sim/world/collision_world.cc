#include "sim/world/collision_world.h"

#include <btBulletCollisionCommon.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "sim/world/segment_grid.h"

namespace semloc::sim {
namespace {
btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// Closest hit that skips the triangles of one owner.
struct FilteredClosestRay : btCollisionWorld::RayResultCallback {
  FilteredClosestRay(const std::vector<int>* owners, int ignore) : owners_(owners), ignore_(ignore) {}
  btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool) override {
    const int tri = r.m_localShapeInfo ? r.m_localShapeInfo->m_triangleIndex : -1;
    const int own = tri >= 0 ? (*owners_)[tri] : CollisionWorld::kWall;
    if (own == ignore_) return m_closestHitFraction;
    if (r.m_hitFraction < m_closestHitFraction) {
      m_closestHitFraction = r.m_hitFraction;
      m_collisionObject = r.m_collisionObject;
      owner = own;
    }
    return m_closestHitFraction;
  }
  const std::vector<int>* owners_;
  int ignore_;
  int owner = CollisionWorld::kIgnoreNone;
};
}  // namespace

struct CollisionWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  btTriangleMesh mesh;
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  btCollisionObject object;
  std::vector<int> owners;  // per triangle
  std::optional<SegmentGrid> planar;  // the same surfaces, for horizontal rays

  void AddQuad(const btVector3& a, const btVector3& b, const btVector3& c, const btVector3& d, int owner) {
    mesh.addTriangle(a, b, c);
    mesh.addTriangle(a, c, d);
    owners.push_back(owner);
    owners.push_back(owner);
  }
};

std::array<Eigen::Vector3d, 8> CollisionWorld::Corners(const MapObject& o) {
  std::array<Eigen::Vector3d, 8> out;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  for (int i = 0; i < 8; ++i) {
    const double lx = (i & 1 ? 0.5 : -0.5) * o.size.x();
    const double ly = (i & 2 ? 0.5 : -0.5) * o.size.y();
    const double z = o.z + (i & 4 ? o.size.z() : 0.0);
    out[i] = {o.x + c * lx - s * ly, o.y + s * lx + c * ly, z};
  }
  return out;
}

CollisionWorld::CollisionWorld(const FloorPlan& plan) : impl_(std::make_unique<Impl>()) {
  impl_->planar.emplace(plan, kWall);
  for (const Wall& w : plan.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      const Eigen::Vector2d& p = w.points[i];
      const Eigen::Vector2d& q = w.points[i + 1];
      if ((p - q).norm() < 1e-9) continue;
      impl_->AddQuad(btVector3(p.x(), p.y(), 0), btVector3(q.x(), q.y(), 0), btVector3(q.x(), q.y(), w.height_m),
                     btVector3(p.x(), p.y(), w.height_m), kWall);
    }
  }
  static constexpr int kFaces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (size_t k = 0; k < plan.objects.size(); ++k) {
    const auto c = Corners(plan.objects[k]);
    for (const auto& f : kFaces) {
      impl_->AddQuad(Bt(c[f[0]]), Bt(c[f[1]]), Bt(c[f[2]]), Bt(c[f[3]]), static_cast<int>(k));
    }
  }
  if (impl_->owners.empty()) return;
  impl_->shape = std::make_unique<btBvhTriangleMeshShape>(&impl_->mesh, true);
  impl_->object.setCollisionShape(impl_->shape.get());
  impl_->world.addCollisionObject(&impl_->object);
  impl_->world.updateAabbs();
}

CollisionWorld::~CollisionWorld() {
  if (impl_ && impl_->shape) impl_->world.removeCollisionObject(&impl_->object);
}

CollisionWorld::Hit CollisionWorld::CastRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                            int ignore_owner, Caster caster) const {
  Hit hit;
  const bool horizontal = from.z() == to.z();
  if (caster == Caster::kPlanar && !horizontal) throw std::invalid_argument("CastRay: the 2D caster takes horizontal rays");
  if (caster != Caster::kBullet && horizontal) {
    const Eigen::Vector2d d = (to - from).head<2>();
    const double length = d.norm();
    if (!(length > 0)) return hit;
    const SegmentGrid::Hit h = impl_->planar->Cast(from.head<2>(), d / length, from.z(), length, ignore_owner);
    if (!h.hit) return hit;
    hit.hit = true;
    hit.distance = h.distance;
    hit.point = from + (h.distance / length) * (to - from);
    hit.owner = h.owner;
    return hit;
  }
  if (!impl_->shape) return hit;
  FilteredClosestRay cb(&impl_->owners, ignore_owner);
  impl_->world.rayTest(Bt(from), Bt(to), cb);
  if (cb.m_collisionObject == nullptr) return hit;
  hit.hit = true;
  hit.distance = cb.m_closestHitFraction * (to - from).norm();
  hit.point = from + cb.m_closestHitFraction * (to - from);
  hit.owner = cb.owner;
  return hit;
}

bool CollisionWorld::LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, int ignore_owner,
                                 Caster caster) const {
  if (caster == Caster::kPlanar) throw std::invalid_argument("LineOfSight: the 2D caster alone cannot see the lids");
  if (caster == Caster::kAuto) {
    switch (impl_->planar->LineOfSight(from, to, ignore_owner)) {
      case SegmentGrid::Sight::kClear: return true;
      case SegmentGrid::Sight::kBlocked: return false;
      case SegmentGrid::Sight::kUndecided: break;
    }
  }
  return !CastRay(from, to, ignore_owner, caster).hit;
}

}  // namespace semloc::sim
