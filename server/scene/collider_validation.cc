#include "scene/collider_validation.h"

#include <cmath>
#include <regex>

#include "scene/enum_check.h"
#include "scene/field_checks.h"

namespace mpm {

void CheckColliderEnums(Problems* p, const v1::Scene& scene) {
  for (int i = 0; i < scene.colliders_size(); ++i)
    CheckEnum<v1::WallBehavior>(p, "colliders[" + std::to_string(i) + "].behavior",
                                scene.colliders(i).behavior());
}

void CheckColliders(Problems* p, Problems* over_limit, const v1::Scene& scene,
                    const SceneLimits& limits, std::set<std::string>* names,
                    std::size_t* mesh_bytes) {
  over_limit->Check(std::size_t(scene.colliders_size()) <= limits.max_colliders, "colliders",
                    Num(scene.colliders_size()) + " colliders is above the limit " +
                        Num(double(limits.max_colliders)));
  static const std::regex kName("[A-Za-z0-9_.-]{1,64}");
  for (int i = 0; i < scene.colliders_size(); ++i) {
    const v1::Collider& c = scene.colliders(i);
    const std::string field = "colliders[" + std::to_string(i) + "]";
    p->Check(std::regex_match(c.name(), kName), field + ".name",
             Quoted(c.name()) + " must be 1 to 64 of A-Z a-z 0-9 _ . -");
    p->Check(names->insert(c.name()).second || c.name().empty(), field + ".name",
             Quoted(c.name()) + " is used by an object or an earlier collider");

    const v1::Transform& tr = c.transform();
    const bool uniform = !tr.has_scale_xyz() ||
                         (tr.scale_xyz().x() == tr.scale_xyz().y() &&
                          tr.scale_xyz().y() == tr.scale_xyz().z());
    switch (c.shape_case()) {
      case v1::Collider::kPlane: {
        const v1::Vec3& n = c.plane().normal();
        CheckVec3Finite(p, field + ".plane.point", c.plane().point());
        CheckVec3Finite(p, field + ".plane.normal", n);
        p->Check(!(n.x() == 0 && n.y() == 0 && n.z() == 0), field + ".plane.normal",
                 "must not be zero");
        p->Check(!tr.has_scale() && !tr.has_scale_xyz(), field + ".transform",
                 "a plane takes no scale");
        break;
      }
      case v1::Collider::kBox:
        Positive(p, field + ".box.size.x", c.box().size().x());
        Positive(p, field + ".box.size.y", c.box().size().y());
        Positive(p, field + ".box.size.z", c.box().size().z());
        break;
      case v1::Collider::kSphere:
        Positive(p, field + ".sphere.radius", c.sphere().radius());
        p->Check(uniform, field + ".transform.scale_xyz",
                 "a sphere collider takes a uniform scale only");
        break;
      case v1::Collider::kCylinder:
        Positive(p, field + ".cylinder.radius", c.cylinder().radius());
        Positive(p, field + ".cylinder.height", c.cylinder().height());
        p->Check(!tr.has_scale_xyz() || tr.scale_xyz().x() == tr.scale_xyz().z(),
                 field + ".transform.scale_xyz", "a cylinder collider needs equal x and z scales");
        break;
      case v1::Collider::kMesh:
        CheckMeshShape(p, field + ".mesh", c.mesh());
        *mesh_bytes += c.mesh().data().size();
        break;
      case v1::Collider::SHAPE_NOT_SET:
        p->Check(false, field, "needs a shape: one of plane, box, sphere, cylinder, mesh");
        break;
    }
    CheckTransform(p, field + ".transform", tr, c.shape_case() == v1::Collider::kMesh);
    InRange(p, field + ".friction", c.friction(), 0, 10, false, false);

    const v1::ColliderMotion& m = c.motion();
    CheckVec3Finite(p, field + ".motion.velocity", m.velocity());
    CheckVec3Finite(p, field + ".motion.angular_velocity", m.angular_velocity());
    if (m.keyframes_size() > 0) {
      const bool constant = m.has_velocity() || m.has_angular_velocity();
      p->Check(!constant, field + ".motion",
               "give velocity / angular_velocity or keyframes, not both");
      over_limit->Check(m.keyframes_size() <= kMaxColliderKeys, field + ".motion.keyframes",
                        Num(m.keyframes_size()) + " keys is above the limit " +
                            Num(kMaxColliderKeys));
      for (int k = 0; k < m.keyframes_size() && k < kMaxColliderKeys; ++k) {
        const v1::ColliderKey& key = m.keyframes(k);
        const std::string kf = field + ".motion.keyframes[" + std::to_string(k) + "]";
        p->Check(std::isfinite(key.time()) && key.time() >= 0, kf + ".time",
                 Num(key.time()) + " must be >= 0");
        if (k > 0)
          p->Check(key.time() > m.keyframes(k - 1).time(), kf + ".time",
                   Num(key.time()) + " is not after the previous key's " +
                       Num(m.keyframes(k - 1).time()));
        CheckVec3Finite(p, kf + ".translation", key.translation());
        CheckVec3Finite(p, kf + ".rotation_deg", key.rotation_deg());
      }
    }
  }
}

}  // namespace mpm
