#include "core/collider.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mpm {
namespace {

struct Motion {
  Vec3d d = Vec3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Vec3d velocity = Vec3d::Zero();
  Vec3d omega = Vec3d::Zero();
};

Motion MotionAt(const ColliderMotion& m, double t) {
  Motion out;
  if (m.keys.empty()) {
    out.d = m.velocity * t;
    const double rate = m.angular_velocity.norm();
    if (rate > 0) out.r = Eigen::AngleAxisd(rate * t, m.angular_velocity / rate);
    out.velocity = m.velocity;
    out.omega = m.angular_velocity;
    return out;
  }
  const std::vector<ColliderKey>& keys = m.keys;
  if (t <= keys.front().time || keys.size() == 1) {
    out.d = keys.front().translation;
    out.r = keys.front().rotation;
    return out;
  }
  if (t >= keys.back().time) {
    out.d = keys.back().translation;
    out.r = keys.back().rotation;
    return out;
  }
  // The segment [a, b] holding t: the last key at or before t.
  const auto next = std::upper_bound(keys.begin(), keys.end(), t,
                                     [](double time, const ColliderKey& k) { return time < k.time; });
  const ColliderKey& b = *next;
  const ColliderKey& a = *(next - 1);
  const double span = b.time - a.time;
  const double s = (t - a.time) / span;
  out.d = a.translation + s * (b.translation - a.translation);
  out.r = a.rotation.slerp(s, b.rotation);
  out.velocity = (b.translation - a.translation) / span;
  // slerp turns at a constant rate about the world axis of b a^-1 (the shorter way round).
  Eigen::Quaterniond turn = b.rotation * a.rotation.conjugate();
  if (turn.w() < 0) turn.coeffs() = -turn.coeffs();
  const Eigen::AngleAxisd aa(turn);
  out.omega = aa.axis() * (aa.angle() / span);
  return out;
}

// Signed distance and outward normal in the shape frame; a null n: the distance only (the
// analytic shapes' normals cost next to nothing, a mesh field's gradient does).
Real ShapeDistance(const Collider& c, const Vec3& y, Vec3* n) {
  Vec3 unused;
  if (!n && c.shape != ColliderShape::kMesh) n = &unused;
  switch (c.shape) {
    case ColliderShape::kPlane:
      *n = c.normal;
      return c.normal.dot(y);
    case ColliderShape::kSphere: {
      const Real r = y.norm();
      *n = r > 0 ? Vec3(y / r) : Vec3(0, 1, 0);
      return r - c.radius;
    }
    case ColliderShape::kBox: {
      const Vec3 q = y.cwiseAbs() - c.half_size;
      const Vec3 sign = y.unaryExpr([](Real v) { return v < 0 ? Real(-1) : Real(1); });
      if ((q.array() > 0).any()) {
        const Vec3 out = q.cwiseMax(Real(0));
        *n = out.cwiseProduct(sign).normalized();
        return out.norm();
      }
      int axis = 0;
      q.maxCoeff(&axis);
      n->setZero();
      (*n)(axis) = sign(axis);
      return q(axis);
    }
    case ColliderShape::kCylinder: {
      // Radial distance in xz, axial distance from the mid-height plane.
      const Real rho = std::hypot(y(0), y(2));
      const Real half = c.height / 2;
      const Real qr = rho - c.radius, qa = std::abs(y(1) - half) - half;
      const Vec3 radial = rho > 0 ? Vec3(y(0) / rho, 0, y(2) / rho) : Vec3(1, 0, 0);
      const Vec3 axial(0, y(1) >= half ? Real(1) : Real(-1), 0);
      if (qr > 0 && qa > 0) {
        const Real d = std::hypot(qr, qa);
        *n = (qr * radial + qa * axial) / d;
        return d;
      }
      if (qr >= qa) {
        *n = radial;
        return qr;
      }
      *n = axial;
      return qa;
    }
    case ColliderShape::kMesh: {
      if (!n) return c.distance->Sample(y, nullptr);
      Vec3 g;
      const Real phi = c.distance->Sample(y, &g);
      const Real len = g.norm();
      *n = len > 0 ? Vec3(g / len) : Vec3::Zero();
      return phi;
    }
  }
  *n = Vec3::Zero();
  return std::numeric_limits<Real>::infinity();
}

}  // namespace

const char* ColliderShapeName(ColliderShape shape) {
  switch (shape) {
    case ColliderShape::kPlane: return "plane";
    case ColliderShape::kBox: return "box";
    case ColliderShape::kSphere: return "sphere";
    case ColliderShape::kCylinder: return "cylinder";
    case ColliderShape::kMesh: return "mesh";
  }
  return "unknown";
}

ColliderPose PoseAt(const Collider& collider, double t) {
  const Motion m = MotionAt(collider.motion, t);
  const Eigen::Matrix3d r = m.r.toRotationMatrix();
  const Eigen::Matrix3d r0 = collider.rest_rotation.cast<double>();
  const Vec3d c = collider.centre;
  // y = R0^T (c + R^T (x - c - d) - T0)
  ColliderPose pose;
  const Eigen::Matrix3d to_shape = r0.transpose() * r.transpose();
  pose.to_shape = to_shape.cast<Real>();
  pose.shape_offset =
      (r0.transpose() * (c - r.transpose() * (c + m.d) - collider.rest_origin.cast<double>()))
          .cast<Real>();
  pose.centre = (c + m.d).cast<Real>();
  pose.velocity = m.velocity.cast<Real>();
  pose.angular_velocity = m.omega.cast<Real>();
  if (collider.shape == ColliderShape::kPlane) {
    const Real inf = std::numeric_limits<Real>::infinity();
    pose.bounds = Eigen::AlignedBox<Real, 3>(Vec3::Constant(-inf), Vec3::Constant(inf));
  } else {
    Eigen::AlignedBox3d box;
    for (int i = 0; i < 8; ++i) {
      const Vec3d corner = collider.rest_bounds.corner(Eigen::AlignedBox3d::CornerType(i));
      box.extend(c + m.d + r * (corner - c));
    }
    pose.bounds = box.cast<Real>();
  }
  return pose;
}

Real ColliderDistance(const Collider& collider, const ColliderPose& pose, const Vec3& x,
                      Vec3* normal) {
  const Vec3 y = pose.to_shape * x + pose.shape_offset;
  if (!normal) return ShapeDistance(collider, y, nullptr);
  Vec3 n;
  const Real phi = ShapeDistance(collider, y, &n);
  *normal = pose.to_shape.transpose() * n;
  return phi;
}

bool ColliderContains(const Collider& collider, const ColliderPose& pose, const Vec3& x,
                      bool inclusive) {
  const Real phi = ColliderDistance(collider, pose, x);
  return phi < 0 || (inclusive && phi <= 0);
}

bool ColliderMayTouch(const Collider& collider, const ColliderPose& pose,
                      const Eigen::AlignedBox<Real, 3>& box) {
  if (!pose.bounds.intersects(box)) return false;
  if (collider.shape == ColliderShape::kMesh) {
    Eigen::AlignedBox<Real, 3> local;
    for (int i = 0; i < 8; ++i)
      local.extend(pose.to_shape * box.corner(Eigen::AlignedBox<Real, 3>::CornerType(i)) +
                   pose.shape_offset);
    return !collider.distance->AllOutside(local);
  }
  Vec3 n;
  const Real reach = Real(0.5) * box.sizes().norm() * Real(1.0001);
  return ColliderDistance(collider, pose, box.center(), &n) <= reach;
}

void PosesAt(const std::vector<Collider>& colliders, double t, double dt, ColliderPoses* poses) {
  poses->grid.resize(colliders.size());
  poses->end.resize(colliders.size());
  for (std::size_t i = 0; i < colliders.size(); ++i) {
    poses->grid[i] = PoseAt(colliders[i], t);
    poses->end[i] = PoseAt(colliders[i], t + dt);
  }
}

}  // namespace mpm
