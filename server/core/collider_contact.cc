#include "core/collider_contact.h"

namespace mpm {

void CollideBlock(const std::vector<Collider>& colliders, const std::vector<ColliderPose>& poses,
                  Real dx, const Vec3i& block, GridNode* nodes) {
  const Vec3 lo = (block * kBlockWidth).cast<Real>() * dx;
  const Eigen::AlignedBox<Real, 3> box(lo, lo + Vec3::Constant(Real(kBlockWidth - 1) * dx));
  for (std::size_t c = 0; c < colliders.size(); ++c) {
    const ColliderPose& pose = poses[c];
    if (!ColliderMayTouch(colliders[c], pose, box)) continue;
    const Collider& collider = colliders[c];
    const bool sticky = collider.contact.behavior == WallBehavior::kSticky;
    for (int i = 0; i < kBlockWidth; ++i)
      for (int j = 0; j < kBlockWidth; ++j)
        for (int k = 0; k < kBlockWidth; ++k) {
          GridNode& node = nodes[NodeInBlock(i, j, k)];
          if (!(node.m > 0)) continue;
          const Vec3 x = lo + Vec3(Real(i), Real(j), Real(k)) * dx;
          if (!ColliderContains(collider, pose, x, sticky)) continue;
          Vec3 n;
          ColliderDistance(collider, pose, x, &n);
          const Vec3 vc = pose.VelocityAt(x);
          Vec3 v_rel = Eigen::Map<Vec3>(node.v) - vc;
          ApplyContact(collider.contact, n, &v_rel);
          Eigen::Map<Vec3>(node.v) = v_rel + vc;
        }
  }
}

std::uint64_t NearColliders(const std::vector<Collider>& colliders,
                            const std::vector<ColliderPose>& poses,
                            const Eigen::AlignedBox<Real, 3>& box) {
  std::uint64_t near = 0;
  for (std::size_t c = 0; c < colliders.size(); ++c)
    if (c >= 64 || ColliderMayTouch(colliders[c], poses[c], box)) near |= std::uint64_t(1) << (c & 63);
  return near;
}

void ProjectOutOfColliders(const std::vector<Collider>& colliders,
                           const std::vector<ColliderPose>& poses, std::uint64_t near, Vec3* x,
                           Vec3* v) {
  for (std::size_t c = 0; c < colliders.size(); ++c) {
    if (c < 64 && !((near >> c) & 1)) continue;
    const ColliderPose& pose = poses[c];
    if (!pose.bounds.contains(*x)) continue;
    if (!ColliderContains(colliders[c], pose, *x, false)) continue;
    Vec3 n;
    const Real phi = ColliderDistance(colliders[c], pose, *x, &n);
    *x -= phi * n;  // onto the surface (a zero n, deep inside a mesh, leaves x)
    const Vec3 vc = pose.VelocityAt(*x);
    Vec3 v_rel = *v - vc;
    if (colliders[c].contact.behavior == WallBehavior::kSticky || n.isZero()) {
      v_rel.setZero();
    } else {
      const Real vn = n.dot(v_rel);
      if (vn < 0) v_rel -= vn * n;
    }
    *v = v_rel + vc;
  }
}

}  // namespace mpm
