#include "scene/scene_colliders.h"

#include <limits>
#include <memory>
#include <utility>

#include "geometry/mesh_distance.h"
#include "scene/object_transform.h"

namespace mpm {
namespace {

Vec3d ToVec(const v1::Vec3& v) { return Vec3d(v.x(), v.y(), v.z()); }

Wall ToContact(const v1::Collider& c) {
  Wall w;
  switch (c.behavior()) {
    case v1::SLIP: w.behavior = WallBehavior::kSlip; break;
    case v1::STICKY: w.behavior = WallBehavior::kSticky; break;
    default: w.behavior = WallBehavior::kSeparate;
  }
  w.friction = Real(c.friction());
  return w;
}

ColliderMotion ToMotion(const v1::ColliderMotion& m) {
  ColliderMotion out;
  out.velocity = ToVec(m.velocity());
  out.angular_velocity = ToVec(m.angular_velocity());
  for (const v1::ColliderKey& k : m.keyframes()) {
    ColliderKey key;
    key.time = k.time();
    key.translation = ToVec(k.translation());
    key.rotation = Eigen::Quaterniond(EulerRotation(k.rotation_deg()));
    out.keys.push_back(key);
  }
  return out;
}

}  // namespace

TriMesh PlaceColliderMesh(const v1::Collider& c, TriMesh mesh) {
  const Placement place = ToPlacement(c.transform(), mesh.vertices);
  for (Vec3d& v : mesh.vertices) v = place.Apply(v);
  if (place.linear.determinant() < 0)
    for (auto& t : mesh.triangles) std::swap(t(1), t(2));
  return mesh;
}

Collider ToCollider(const v1::Collider& c, const TriMesh* placed_mesh) {
  Collider out;
  out.contact = ToContact(c);
  out.motion = ToMotion(c.motion());
  const v1::Transform& tr = c.transform();
  const Eigen::Matrix3d r = EulerRotation(tr.rotation_deg());
  const Vec3d t = ToVec(tr.translation());
  const Vec3d scale = TransformScale(tr);
  out.rest_rotation = r.cast<Real>();
  out.rest_origin = t.cast<Real>();
  Eigen::AlignedBox3d local;  // the solid's bounds in its shape frame
  switch (c.shape_case()) {
    case v1::Collider::kPlane: {
      out.shape = ColliderShape::kPlane;
      // The shape frame: origin at the placed point, axes the transform's rotation.
      const Vec3d point = r * ToVec(c.plane().point()) + t;
      out.rest_origin = point.cast<Real>();
      out.normal = ToVec(c.plane().normal()).normalized().cast<Real>();
      out.centre = point;
      return out;
    }
    case v1::Collider::kBox: {
      out.shape = ColliderShape::kBox;
      const Vec3d half = 0.5 * ToVec(c.box().size()).cwiseProduct(scale);
      out.half_size = half.cast<Real>();
      local = Eigen::AlignedBox3d(-half, half);
      break;
    }
    case v1::Collider::kSphere: {
      out.shape = ColliderShape::kSphere;
      const double radius = c.sphere().radius() * scale.x();
      out.radius = Real(radius);
      local = Eigen::AlignedBox3d(Vec3d::Constant(-radius), Vec3d::Constant(radius));
      break;
    }
    case v1::Collider::kCylinder: {
      out.shape = ColliderShape::kCylinder;
      const double radius = c.cylinder().radius() * scale.x();
      const double height = c.cylinder().height() * scale.y();
      out.radius = Real(radius);
      out.height = Real(height);
      local = Eigen::AlignedBox3d(Vec3d(-radius, 0, -radius), Vec3d(radius, height, radius));
      break;
    }
    default: {
      // A mesh: its field is in world coordinates at time 0 (the placed mesh's).
      out.shape = ColliderShape::kMesh;
      out.rest_rotation.setIdentity();
      out.rest_origin.setZero();
      for (const Vec3d& v : placed_mesh->vertices) out.rest_bounds.extend(v);
      out.centre = out.rest_bounds.center();
      return out;
    }
  }
  for (int i = 0; i < 8; ++i)
    out.rest_bounds.extend(r * local.corner(Eigen::AlignedBox3d::CornerType(i)) + t);
  out.centre = out.rest_bounds.center();
  return out;
}

Status BuildColliderField(const TriMesh& placed_mesh, double dx, const CancelFn& cancelled,
                          Collider* collider) {
  auto field = std::make_shared<DistanceGrid>();
  if (Status s = BuildMeshDistance(placed_mesh, Real(kColliderFieldSpacingCells * dx),
                                   Real(kColliderFieldBandCells * dx), cancelled, field.get());
      !s.ok())
    return s;
  collider->distance = std::move(field);
  return Status::Ok();
}

std::size_t EstimateColliderFieldBytes(const Eigen::AlignedBox3d& bounds, double area, double dx) {
  return EstimateMeshDistanceBytes(bounds, area, Real(kColliderFieldSpacingCells * dx),
                                   Real(kColliderFieldBandCells * dx));
}

}  // namespace mpm
