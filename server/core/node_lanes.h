// One grid node (xyz, mass: 4 Reals) as a 4-lane GCC vector. Lanes built from scalars and
// whole-node loads and stores stay in registers; an Eigen Vec4 assembled from a Vec3 and a
// scalar, or written one lane at a time, goes through the stack, and the wide reload that
// follows defeats store-to-load forwarding (a stall of some 20 cycles each time).
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "core/types.h"

namespace mpm {

typedef Real NodeLanes __attribute__((vector_size(4 * sizeof(Real))));
using NodeLaneBit = std::conditional_t<sizeof(Real) == 4, std::int32_t, std::int64_t>;

// Stores the node (4 Reals) at `p` whole.
inline void StoreNode(Real* p, const NodeLanes& n) { std::memcpy(p, &n, sizeof n); }

// A z row of a grid block: kBlockWidth = 4 nodes, 16 lanes (one AVX-512 register, two AVX2).
// Rows are always loaded and stored whole at the same addresses, so forwarding holds.
typedef Real NodeRow __attribute__((vector_size(16 * sizeof(Real))));
typedef NodeLaneBit NodeRowBits __attribute__((vector_size(16 * sizeof(Real))));

inline NodeRow LoadRow(const Real* p) {
  NodeRow r;
  std::memcpy(&r, p, sizeof r);
  return r;
}
inline void StoreRow(Real* p, const NodeRow& r) { std::memcpy(p, &r, sizeof r); }

// The row with its 4th node's lanes zeroed (exactly, whatever they held).
inline NodeRow DropFourthNode(const NodeRow& row) {
  constexpr NodeLaneBit k1 = ~NodeLaneBit(0);
  constexpr NodeRowBits kFirstThree{k1, k1, k1, k1, k1, k1, k1, k1, k1, k1, k1, k1, 0, 0, 0, 0};
  return reinterpret_cast<NodeRow>(reinterpret_cast<NodeRowBits>(row) & kFirstThree);
}

// The sums of the 4 nodes of rows a, b, c, d, lane by lane ((n0 + n2) + (n1 + n3) each), as
// the 4 nodes of one row.
inline NodeRow SumNodes4(const NodeRow& a, const NodeRow& b, const NodeRow& c, const NodeRow& d) {
  const NodeRow ab = __builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23) +
                     __builtin_shufflevector(a, b, 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
  const NodeRow cd = __builtin_shufflevector(c, d, 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23) +
                     __builtin_shufflevector(c, d, 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
  return __builtin_shufflevector(ab, cd, 0, 1, 2, 3, 8, 9, 10, 11, 16, 17, 18, 19, 24, 25, 26, 27) +
         __builtin_shufflevector(ab, cd, 4, 5, 6, 7, 12, 13, 14, 15, 20, 21, 22, 23, 28, 29, 30, 31);
}

// The row's first node in all 4 nodes.
inline NodeRow FirstNodeEverywhere(const NodeRow& row) {
  return __builtin_shufflevector(row, row, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3);
}

// Lanes 0-2, 4-6, 8-10, 12-14 (each node's xyz) moved to lanes 0-11; lanes 12-15 zero.
inline NodeRow PackXyz(const NodeRow& row) {
  const NodeRow zero{};
  return __builtin_shufflevector(row, zero, 0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, 16, 16, 16, 16);
}

// Each node's mass (lane 3, 7, 11, 15) in all four of its lanes. GCC and clang (the fuzz build)
// spell the shuffle differently.
inline NodeRow MassLanes(const NodeRow& row) {
#if defined(__clang__)
  return __builtin_shufflevector(row, row, 3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15);
#else
  constexpr NodeRowBits kMassLane{3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15};
  return __builtin_shuffle(row, kMassLane);
#endif
}

}  // namespace mpm
