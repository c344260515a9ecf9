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

// The sum of a row's 4 nodes, lane by lane: (n0 + n2) + (n1 + n3).
inline NodeLanes SumNodes(const NodeRow& row) {
  typedef Real NodePair __attribute__((vector_size(8 * sizeof(Real))));
  const NodePair pair = __builtin_shufflevector(row, row, 0, 1, 2, 3, 4, 5, 6, 7) +
                        __builtin_shufflevector(row, row, 8, 9, 10, 11, 12, 13, 14, 15);
  return __builtin_shufflevector(pair, pair, 0, 1, 2, 3) + __builtin_shufflevector(pair, pair, 4, 5, 6, 7);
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
