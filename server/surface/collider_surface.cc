#include "surface/collider_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace mpm {
namespace {

using Vec3f = Eigen::Vector3f;
using Triangle = std::array<std::uint32_t, 3>;

std::uint32_t AddVertex(SurfaceMesh* m, const Vec3f& x, const Vec3f& n) {
  m->vertices.push_back(x);
  m->normals.push_back(n);
  return static_cast<std::uint32_t>(m->vertices.size() - 1);
}

// Box: per face (axis a, side s) a quad of 4 vertices with the face's normal.
SurfaceMesh Box(const Vec3f& half) {
  SurfaceMesh m;
  for (int a = 0; a < 3; ++a) {
    for (const float s : {-1.f, 1.f}) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;  // (u, v, a) right-handed
      Vec3f n = Vec3f::Zero();
      n[a] = s;
      std::uint32_t q[4];
      const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int k = 0; k < 4; ++k) {
        Vec3f x;
        x[a] = s * half[a];
        x[u] = corners[k][0] * half[u];
        x[v] = corners[k][1] * half[v];
        q[k] = AddVertex(&m, x, n);
      }
      // Counter-clockwise about +a for s = 1; reversed for the -a face.
      if (s > 0) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
      } else {
        m.triangles.push_back({q[0], q[2], q[1]});
        m.triangles.push_back({q[0], q[3], q[2]});
      }
    }
  }
  return m;
}

// UV sphere about +y: the poles and kSphereRings - 1 rings of kSphereSegments vertices.
SurfaceMesh Sphere(float radius) {
  SurfaceMesh m;
  constexpr int kS = kSphereSegments, kR = kSphereRings;
  const std::uint32_t north = AddVertex(&m, Vec3f(0, radius, 0), Vec3f(0, 1, 0));
  for (int r = 1; r < kR; ++r) {
    const double theta = M_PI * r / kR;  // from +y
    for (int s = 0; s < kS; ++s) {
      const double phi = 2 * M_PI * s / kS;
      const Vec3f n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                    float(-std::sin(theta) * std::sin(phi)));
      AddVertex(&m, radius * n, n);
    }
  }
  const std::uint32_t south = AddVertex(&m, Vec3f(0, -radius, 0), Vec3f(0, -1, 0));
  // Ring r (1-based) vertex s: 1 + (r - 1) kS + s. phi grows counter-clockwise seen from +y.
  const auto at = [](int r, int s) { return static_cast<std::uint32_t>(1 + (r - 1) * kS + (s % kS)); };
  for (int s = 0; s < kS; ++s) {
    m.triangles.push_back({north, at(1, s), at(1, s + 1)});
    for (int r = 1; r + 1 < kR; ++r) {
      m.triangles.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      m.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
    m.triangles.push_back({south, at(kR - 1, s + 1), at(kR - 1, s)});
  }
  return m;
}

// Cylinder along +y from 0 to height: side with radial normals, caps with axial ones.
SurfaceMesh Cylinder(float radius, float height) {
  SurfaceMesh m;
  constexpr int kS = kCylinderSegments;
  const auto radial = [](int s) {
    const double phi = 2 * M_PI * s / kS;
    return Vec3f(float(std::cos(phi)), 0, float(-std::sin(phi)));  // counter-clockwise from +y
  };
  for (int s = 0; s < kS; ++s) {
    const Vec3f n = radial(s);
    AddVertex(&m, radius * n, n);                         // 2 s: bottom
    AddVertex(&m, radius * n + Vec3f(0, height, 0), n);   // 2 s + 1: top
  }
  for (int s = 0; s < kS; ++s) {
    const auto b0 = std::uint32_t(2 * s), t0 = b0 + 1;
    const auto b1 = std::uint32_t(2 * ((s + 1) % kS)), t1 = b1 + 1;
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
  }
  for (const bool top : {false, true}) {
    const Vec3f n(0, top ? 1.f : -1.f, 0);
    const Vec3f lift(0, top ? height : 0.f, 0);
    const std::uint32_t centre = AddVertex(&m, lift, n);
    for (int s = 0; s < kS; ++s) AddVertex(&m, radius * radial(s) + lift, n);
    for (int s = 0; s < kS; ++s) {
      const std::uint32_t a = centre + 1 + s, b = centre + 1 + (s + 1) % kS;
      m.triangles.push_back(top ? Triangle{centre, a, b} : Triangle{centre, b, a});
    }
  }
  return m;
}

}  // namespace

SurfaceMesh ShapeSurface(const Collider& c) {
  switch (c.shape) {
    case ColliderShape::kBox: return Box(c.half_size.cast<float>());
    case ColliderShape::kSphere: return Sphere(float(c.radius));
    case ColliderShape::kCylinder: return Cylinder(float(c.radius), float(c.height));
    case ColliderShape::kPlane:
    case ColliderShape::kMesh: break;
  }
  return {};
}

SurfaceMesh MeshSurface(std::span<const Vec3d> vertices, std::span<const Eigen::Vector3i> triangles) {
  SurfaceMesh m;
  m.vertices.reserve(vertices.size());
  for (const Vec3d& v : vertices) m.vertices.push_back(v.cast<float>());
  std::vector<Vec3d> sum(vertices.size(), Vec3d::Zero());
  m.triangles.reserve(triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    m.triangles.push_back({std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
    // Twice the area times the unit normal: area-weighted.
    const Vec3d n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int k = 0; k < 3; ++k) sum[t[k]] += n;
  }
  m.normals.reserve(vertices.size());
  for (const Vec3d& n : sum) {
    const double len = n.norm();
    m.normals.push_back(len > 0 ? Vec3f((n / len).cast<float>()) : Vec3f::Zero());
  }
  return m;
}

void PlaceSurface(const SurfaceMesh& shape, const ColliderPose& pose, SurfaceMesh* out) {
  // x = to_shape^T (y - shape_offset): the inverse of a rotation is its transpose.
  const Eigen::Matrix3f to_world = pose.to_shape.transpose().cast<float>();
  const Vec3f offset = pose.shape_offset.cast<float>();
  out->vertices.resize(shape.vertices.size());
  for (std::size_t i = 0; i < shape.vertices.size(); ++i)
    out->vertices[i] = to_world * (shape.vertices[i] - offset);
  out->normals.resize(shape.normals.size());
  for (std::size_t i = 0; i < shape.normals.size(); ++i) out->normals[i] = to_world * shape.normals[i];
  out->triangles = shape.triangles;
}

SurfaceMesh PlaneInBox(const Vec3d& point, const Vec3d& normal, const Vec3d& extent) {
  SurfaceMesh m;
  const double scale = extent.maxCoeff();
  const double eps = 1e-9 * scale;
  // Where the plane crosses the box's 12 edges (an edge lying in the plane gives its ends).
  std::vector<Vec3d> points;
  const auto corner = [&](int i) {
    return Vec3d(i & 1 ? extent.x() : 0, i & 2 ? extent.y() : 0, i & 4 ? extent.z() : 0);
  };
  for (int i = 0; i < 8; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (i & (1 << a)) continue;
      const Vec3d p = corner(i), q = corner(i | (1 << a));
      const double dp = normal.dot(p - point), dq = normal.dot(q - point);
      if (std::abs(dp) <= eps) points.push_back(p);
      if (std::abs(dq) <= eps) points.push_back(q);
      if ((dp < -eps && dq > eps) || (dp > eps && dq < -eps)) points.push_back(p + dp / (dp - dq) * (q - p));
    }
  }
  // Distinct points, in angle order about their centroid (counter-clockwise about the normal).
  std::vector<Vec3d> distinct;
  for (const Vec3d& p : points)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const Vec3d& d) { return (d - p).norm() <= 1e-7 * scale; }))
      distinct.push_back(p);
  if (distinct.size() < 3) return m;
  Vec3d centroid = Vec3d::Zero();
  for (const Vec3d& p : distinct) centroid += p;
  centroid /= double(distinct.size());
  const Vec3d n = normal.normalized();
  const Vec3d u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<std::pair<double, Vec3d>> ordered;
  for (const Vec3d& p : distinct) ordered.push_back({std::atan2((p - centroid).dot(v), (p - centroid).dot(u)), p});
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const Vec3f nf = n.cast<float>();
  for (const auto& [angle, p] : ordered) AddVertex(&m, p.cast<float>(), nf);
  for (std::uint32_t k = 1; k + 1 < ordered.size(); ++k) m.triangles.push_back({0, k, k + 1});
  return m;
}

ColliderSurface::ColliderSurface(const Collider& collider, const Vec3d& extent, SurfaceMesh mesh)
    : collider_(collider), extent_(extent) {
  shape_ = collider.shape == ColliderShape::kMesh ? std::move(mesh) : ShapeSurface(collider);
}

void ColliderSurface::At(double t, SurfaceMesh* out) const {
  const ColliderPose pose = PoseAt(collider_, t);
  if (collider_.shape == ColliderShape::kPlane) {
    // The shape plane y . normal = 0 in the world: normal to_shape^T normal, through the image of y = 0.
    const Eigen::Matrix3d to_world = pose.to_shape.transpose().cast<double>();
    const Vec3d point = -(to_world * pose.shape_offset.cast<double>());
    *out = PlaneInBox(point, to_world * collider_.normal.cast<double>(), extent_);
    return;
  }
  PlaceSurface(shape_, pose, out);
}

}  // namespace mpm
