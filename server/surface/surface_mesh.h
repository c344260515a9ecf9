// An indexed triangle mesh as the mesher produces it and the exporters write it: float32
// vertices and unit normals, uint32 triangles. Units are those of the particle positions it
// was built from (the simulation's domain units).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace mpm {

struct SurfaceMesh {
  std::vector<Eigen::Vector3f> vertices;  // V positions
  std::vector<Eigen::Vector3f> normals;   // V unit outward normals (may be empty)
  // T triangles of vertex indices, counter-clockwise seen from outside, so that
  // (b - a) x (c - a) points outward.
  std::vector<std::array<std::uint32_t, 3>> triangles;

  void Clear() {
    vertices.clear();
    normals.clear();
    triangles.clear();
  }
};

}  // namespace mpm
