// Four consecutive nodes (xyz, mass: 4 Reals each) of a z row as one 16-lane vector, so a
// particle's three stencil nodes along z are one load, one multiply-add and one store: one
// 512-bit register with AVX-512, two with AVX2, four with SSE (GCC vector extensions pick).
// Lanes 4 g .. 4 g + 3 hold node g; the kernels keep node 3's lanes at zero weight.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "core/types.h"

namespace mpm {

inline constexpr int kRowLanes = 16;
typedef Real NodeRow __attribute__((vector_size(kRowLanes * sizeof(Real))));
using RowLaneBits = std::conditional_t<sizeof(Real) == 4, std::int32_t, std::int64_t>;
typedef RowLaneBits NodeRowBits __attribute__((vector_size(kRowLanes * sizeof(Real))));
// One node (xyz, mass) as a 4-lane vector, and its lanes as bits.
typedef Real NodeLanes __attribute__((vector_size(4 * sizeof(Real))));
typedef RowLaneBits NodeLaneBits __attribute__((vector_size(4 * sizeof(Real))));

// Unaligned load and store of the 4 nodes starting at `p` (16 Reals).
inline NodeRow LoadRow(const Real* p) {
  NodeRow r;
  std::memcpy(&r, p, sizeof r);
  return r;
}
inline void StoreRow(Real* p, const NodeRow& r) { std::memcpy(p, &r, sizeof r); }

// node += d for the node (4 Reals) at `p`, whole-node load and store.
inline void AddToNode(Real* p, const NodeLanes& d) {
  NodeLanes n;
  std::memcpy(&n, p, sizeof n);
  n += d;
  std::memcpy(p, &n, sizeof n);
}

// (a, a, a, 0) with each entry a node of 4 lanes.
inline NodeRow Repeat3(const Vec4& a) {
  return NodeRow{a(0), a(1), a(2), a(3), a(0), a(1), a(2), a(3),
                 a(0), a(1), a(2), a(3), 0,    0,    0,    0};
}

// (a, b, c, 0) node by node.
inline NodeRow Nodes3(const Vec4& a, const Vec4& b, const Vec4& c) {
  return NodeRow{a(0), a(1), a(2), a(3), b(0), b(1), b(2), b(3),
                 c(0), c(1), c(2), c(3), 0,    0,    0,    0};
}

// Per-node weights (w0, w1, w2, 0), each repeated over the node's 4 lanes.
inline NodeRow NodeWeights3(const Real w[3]) {
  return NodeRow{w[0], w[0], w[0], w[0], w[1], w[1], w[1], w[1],
                 w[2], w[2], w[2], w[2], 0,    0,    0,    0};
}

// r with node 3's lanes cleared bit-wise (so garbage there, even NaN, cannot leak through a
// zero weight).
inline NodeRow ClearNode3(const NodeRow& r) {
  constexpr RowLaneBits k = ~RowLaneBits(0);
  const NodeRowBits mask{k, k, k, k, k, k, k, k, k, k, k, k, 0, 0, 0, 0};
  return reinterpret_cast<NodeRow>(reinterpret_cast<NodeRowBits>(r) & mask);
}

// Node g (0..3) of r.
inline Vec4 RowNode(const NodeRow& r, int g) {
  return Vec4(r[4 * g], r[4 * g + 1], r[4 * g + 2], r[4 * g + 3]);
}

}  // namespace mpm
