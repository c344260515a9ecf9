// Frames with known contents for the wire tests, and an exact comparison of two frames.
#pragma once

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "frame/frame.h"

namespace mpm::test {

// Frame 7 at t = 7/120 s with n particles in [0, 1) x [0, 0.5) x [0, 1), velocities in
// [-0.5, 0.5), material i % 3 and object i % 2, and `meshes` meshes: mesh m has 4 + m random
// vertices with normals (0, 1, 0) and the triangles (0 1 2), (0 2 3). The same every call.
inline Frame MakeFrame(std::size_t n, int meshes) {
  Frame f;
  f.index = 7;
  f.time = 7 / 120.0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  for (std::size_t i = 0; i < 3 * n; ++i) f.positions.push_back(u(rng) * (i % 3 == 1 ? 0.5f : 1.0f));
  for (std::size_t i = 0; i < 3 * n; ++i) f.velocities.push_back(u(rng) - 0.5f);
  for (std::size_t i = 0; i < n; ++i) f.material.push_back(std::uint16_t(i % 3));
  for (std::size_t i = 0; i < n; ++i) f.object.push_back(std::uint16_t(i % 2));
  for (int m = 0; m < meshes; ++m) {
    SurfaceMesh mesh;
    for (int v = 0; v < 4 + m; ++v) {
      mesh.vertices.emplace_back(u(rng), u(rng), u(rng));
      mesh.normals.emplace_back(0, 1, 0);
    }
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    f.meshes.push_back(mesh);
  }
  return f;
}

// Whether two arrays hold the same bits (so -0 differs from 0 and NaN equals itself).
template <class T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Expects `got` to hold exactly `want`'s index, time and arrays (meshes included), bit for bit.
inline void ExpectSameFrame(const Frame& got, const Frame& want) {
  EXPECT_EQ(got.index, want.index);
  EXPECT_EQ(got.time, want.time);
  EXPECT_TRUE(SameBits(got.positions, want.positions)) << got.positions.size() << " positions";
  EXPECT_TRUE(SameBits(got.velocities, want.velocities)) << got.velocities.size() << " velocities";
  EXPECT_TRUE(SameBits(got.material, want.material)) << got.material.size() << " material ids";
  EXPECT_TRUE(SameBits(got.object, want.object)) << got.object.size() << " object ids";
  for (const auto group : {&Frame::meshes, &Frame::collider_meshes}) {
    const char* what = group == &Frame::meshes ? "mesh " : "collider mesh ";
    const std::vector<SurfaceMesh>&g = got.*group, &w = want.*group;
    ASSERT_EQ(g.size(), w.size()) << what;
    for (std::size_t m = 0; m < w.size(); ++m) {
      EXPECT_TRUE(SameBits(g[m].vertices, w[m].vertices)) << what << m;
      EXPECT_TRUE(SameBits(g[m].normals, w[m].normals)) << what << m;
      EXPECT_TRUE(SameBits(g[m].triangles, w[m].triangles)) << what << m;
    }
  }
}

}  // namespace mpm::test
