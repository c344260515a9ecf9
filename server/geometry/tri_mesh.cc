#include "geometry/tri_mesh.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace mpm {

TriangleCorners ValidTriangleCorners(const TriMesh& mesh) {
  TriangleCorners out;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
    for (int c = 0; c < 3; ++c) out.corners.push_back(mesh.vertices[t(c)]);
    out.centroids.push_back((mesh.vertices[t(0)] + mesh.vertices[t(1)] + mesh.vertices[t(2)]) / 3);
  }
  return out;
}

int MedianSplit(std::vector<int>* order, int begin, int end, const std::vector<Vec3d>& centroids) {
  Eigen::AlignedBox3d box;
  for (int t = begin; t < end; ++t) box.extend(centroids[(*order)[t]]);
  int axis;
  box.sizes().maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(order->begin() + begin, order->begin() + middle, order->begin() + end,
                   [&](int a, int b) {
                     const double ca = centroids[a](axis), cb = centroids[b](axis);
                     return ca < cb || (ca == cb && a < b);
                   });
  return middle;
}

MeshCheck CheckMesh(const TriMesh& mesh) {
  MeshCheck check;
  check.vertices = mesh.vertices.size();
  check.triangles = mesh.triangles.size();
  for (const Vec3d& v : mesh.vertices) check.bounds.extend(v);

  // Count edge uses over the triangles with three distinct in-range indices.
  // Edge key: the two vertex indices, smaller first.
  auto key = [](int a, int b) {
    const auto i = static_cast<std::uint32_t>(a), j = static_cast<std::uint32_t>(b);
    return (std::uint64_t(std::min(i, j)) << 32) | std::max(i, j);
  };
  std::unordered_map<std::uint64_t, std::uint32_t> edge_uses;
  edge_uses.reserve(mesh.triangles.size() * 3 / 2 + 1);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
    for (int e = 0; e < 3; ++e) ++edge_uses[key(t(e), t((e + 1) % 3))];
  }
  check.edges = edge_uses.size();
  Vec3d boundary_sum = Vec3d::Zero();
  for (const auto& [edge, uses] : edge_uses) {
    if (uses == 1) {
      ++check.boundary_edges;
      boundary_sum += mesh.vertices[edge >> 32] + mesh.vertices[edge & 0xFFFFFFFFu];
    }
    if (uses > 2) ++check.non_manifold_edges;
  }

  // Area and volume about the origin o.
  Vec3d origin = Vec3d::Zero();
  if (check.boundary_edges > 0) {
    origin = boundary_sum / (2.0 * check.boundary_edges);
  } else if (!check.bounds.isEmpty()) {
    origin = check.bounds.center();
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) {
      ++check.degenerate_triangles;
      continue;
    }
    const Vec3d a = mesh.vertices[t(0)] - origin, b = mesh.vertices[t(1)] - origin,
                c = mesh.vertices[t(2)] - origin;
    const Vec3d cross = (b - a).cross(c - a);
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (cross.norm() <= 1e-12 * longest2) ++check.degenerate_triangles;
    check.area += 0.5 * cross.norm();
    check.signed_volume += a.dot(b.cross(c)) / 6;
  }
  return check;
}

std::vector<int> IdentityOrder(int count) {
  std::vector<int> order(count);
  for (int t = 0; t < count; ++t) order[t] = t;
  return order;
}

std::vector<Vec3d> CornersInOrder(const std::vector<Vec3d>& corners, const std::vector<int>& order) {
  std::vector<Vec3d> out(corners.size());
  for (std::size_t t = 0; t < order.size(); ++t)
    for (int c = 0; c < 3; ++c) out[3 * t + c] = corners[3 * std::size_t(order[t]) + c];
  return out;
}

}  // namespace mpm
