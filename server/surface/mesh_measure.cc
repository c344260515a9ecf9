#include "surface/mesh_measure.h"

#include <cstdint>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>

namespace mpm {

MeshMeasure Measure(const SurfaceMesh& mesh) {
  MeshMeasure m;
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<char> used(nv, 0);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    m.area += 0.5 * (b - a).cross(c - a).norm();
    m.volume += a.dot(b.cross(c)) / 6;
    for (int e = 0; e < 3; ++e) used[t[e]] = 1;
    const std::uint32_t r0 = find(t[0]);
    for (int e = 1; e < 3; ++e) {
      const std::uint32_t r = find(t[e]);
      if (r != r0) parent[r] = r0;
    }
  }
  for (std::uint32_t v = 0; v < nv; ++v) m.components += used[v] && find(v) == v;
  return m;
}

}  // namespace mpm
