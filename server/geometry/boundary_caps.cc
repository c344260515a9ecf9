#include "geometry/boundary_caps.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace mpm {

TriMesh BoundaryCaps(const TriMesh& mesh) {
  // Net use of each undirected edge (key: smaller index << 32 | larger), + for smaller -> larger.
  std::unordered_map<std::uint64_t, int> net;
  net.reserve(mesh.triangles.size() * 3 / 2 + 1);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
    for (int e = 0; e < 3; ++e) {
      const auto a = std::uint32_t(t(e)), b = std::uint32_t(t((e + 1) % 3));
      net[(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b)] += a < b ? 1 : -1;
    }
  }
  std::vector<std::pair<std::uint64_t, int>> open;
  for (const auto& [key, k] : net)
    if (k != 0) open.emplace_back(key, k);
  TriMesh caps;
  if (open.empty()) return caps;
  std::sort(open.begin(), open.end());

  // Rim vertices, renumbered in order of first use, joined into rims by union-find.
  std::unordered_map<std::uint32_t, int> local;
  std::vector<int> parent;
  auto vertex = [&](std::uint32_t v) {
    auto [it, inserted] = local.try_emplace(v, int(caps.vertices.size()));
    if (inserted) {
      caps.vertices.push_back(mesh.vertices[v]);
      parent.push_back(it->second);
    }
    return it->second;
  };
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<std::pair<int, int>> edges;  // (a, b) with a -> b the net direction, k times
  for (const auto& [key, k] : open) {
    int a = vertex(std::uint32_t(key >> 32)), b = vertex(std::uint32_t(key & 0xFFFFFFFFu));
    if (k < 0) std::swap(a, b);
    for (int i = 0; i < std::abs(k); ++i) edges.emplace_back(a, b);
    const int ra = find(a), rb = find(b);
    parent[std::max(ra, rb)] = std::min(ra, rb);
  }

  // One fan centre per rim (the mean of its vertices), after the rim vertices.
  const int rim_vertices = int(caps.vertices.size());
  std::vector<int> centre(rim_vertices, -1);
  std::vector<int> count;
  for (int v = 0; v < rim_vertices; ++v) {
    const int r = find(v);
    if (centre[r] < 0) {
      centre[r] = int(caps.vertices.size());
      caps.vertices.push_back(Vec3d::Zero());
      count.push_back(0);
    }
    caps.vertices[centre[r]] += caps.vertices[v];
    ++count[centre[r] - rim_vertices];
  }
  for (int c = 0; c < int(count.size()); ++c) caps.vertices[rim_vertices + c] /= count[c];
  for (const auto& [a, b] : edges) caps.triangles.emplace_back(b, a, centre[find(a)]);
  return caps;
}

}  // namespace mpm
