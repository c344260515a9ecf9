// What DensityField's splats share (density_field.cc, in_order_splat.cc): the map from
// positions (m) to internal grid coordinates and block keys, and the per-particle-block
// scatter buffer, (W + 2)^3 floats (z fastest) holding the block's nodes and the 2-node
// overhang its particles' stencils reach along +x, +y, +z.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/types.h"
#include "surface/density_field.h"

namespace mpm {

inline constexpr int kFieldScatterWidth = kFieldBlockWidth + 2;
// One float of padding: a 4-wide row update of the last row reads and adds 0 one past it.
inline constexpr int kFieldScatterNodes = kFieldScatterWidth * kFieldScatterWidth * kFieldScatterWidth + 1;

// Fewer particles than this: a splat runs on one thread (waking a team costs more).
inline constexpr std::size_t kFieldMinParallelParticles = 16384;

// A DensityField's map from positions to internal grid coordinates and block keys.
struct FieldGridMap {
  Real inv_h;
  Vec3 max_grid;
  int shift;
  Vec3i blocks;
  float AxisCoord(Real x, int a) const {
    return static_cast<float>(std::clamp(x * inv_h, Real(0), max_grid(a)) + shift);
  }
  std::array<float, 3> Coord(const Vec3& x) const { return {AxisCoord(x(0), 0), AxisCoord(x(1), 1), AxisCoord(x(2), 2)}; }
  std::uint32_t KeyOfBlock(const Vec3i& b) const {
    return static_cast<std::uint32_t>((std::int64_t(b(0)) * blocks(1) + b(1)) * blocks(2) + b(2));
  }
  // Key of the block holding g's stencil base (truncation is the floor: g >= shift >= 0.5).
  std::uint32_t KeyOf(const std::array<float, 3>& g, Vec3i* block) const {
    for (int a = 0; a < 3; ++a) (*block)(a) = static_cast<int>(g[a] - 0.5f) >> kFieldBlockBits;
    return KeyOfBlock(*block);
  }
};

// The quadratic B-spline weights of nodes base, base + 1, base + 2 along one axis at internal
// grid coordinate g; returns base.
inline int AxisWeights(float g, float* w0, float* w1, float* w2) {
  const int base = static_cast<int>(g - 0.5f);
  const float f = g - static_cast<float>(base);  // in [0.5, 1.5)
  *w0 = 0.5f * (1.5f - f) * (1.5f - f);
  *w1 = 0.75f - (f - 1) * (f - 1);
  *w2 = 0.5f * (f - 0.5f) * (f - 0.5f);
  return base;
}

// Adds the 27 weights w[0][a] * w[1][b] * w[2][c] of a particle with stencil base lb (nodes in
// its block's scatter buffer `buf`) there; returns the +x / +y / +z neighbour bits its stencil
// reaches (bit 2: x).
inline int AddStencil(const float (&w)[3][3], const int (&lb)[3], float* buf) {
  float* row0 = buf + (lb[0] * kFieldScatterWidth + lb[1]) * kFieldScatterWidth + lb[2];
  // 4-wide row updates (the 4th weight is 0; rows and the buffer have room for it). wz is a
  // vector built in registers: stored as floats and loaded as a vector it stalls the load.
  using Float4 = float __attribute__((vector_size(16)));
  const Float4 wz = {w[2][0], w[2][1], w[2][2], 0.f};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      float* row = row0 + (a * kFieldScatterWidth + b) * kFieldScatterWidth;
      Float4 v;
      std::memcpy(&v, row, sizeof v);
      v += (w[0][a] * w[1][b]) * wz;
      std::memcpy(row, &v, sizeof v);
    }
  return ((lb[0] >= kFieldBlockWidth - 2) << 2) | ((lb[1] >= kFieldBlockWidth - 2) << 1) | (lb[2] >= kFieldBlockWidth - 2);
}

}  // namespace mpm
