#include "core/grid_update.h"

#include <algorithm>
#include <cmath>

#include "core/collider_contact.h"
#include "core/hot_kernel.h"
#include "core/node_lanes.h"

namespace mpm {

void ApplyWall(const Wall& wall, int axis, Real sign, Real v[3]) {
  if (wall.behavior == WallBehavior::kSticky) {
    v[0] = v[1] = v[2] = 0;
    return;
  }
  const Real vn = sign * v[axis];
  if (wall.behavior == WallBehavior::kSeparate && vn >= 0) return;
  v[axis] = 0;  // v - (n.v) n for n = sign e_axis
  if (wall.friction > 0) {
    const Real vt_norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const Real scale = vt_norm > 0 ? std::max(Real(0), 1 - wall.friction * std::abs(vn) / vt_norm)
                                   : Real(0);
    v[0] *= scale;
    v[1] *= scale;
    v[2] *= scale;
  }
}

namespace {

// The lanes of a z row (4 nodes of (v, m)) that a frictionless wall may zero: for nodes
// k0 <= k < k1, the normal component `axis`, or all of v for a sticky wall.
NodeRowBits FrictionlessWallLanes(WallBehavior behavior, int axis, int k0, int k1) {
  NodeRowBits lanes{};
  for (int l = 0; l < 4 * kBlockWidth; ++l) {
    const int k = l / 4, c = l % 4;
    const bool component = behavior == WallBehavior::kSticky ? c < 3 : c == axis;
    lanes[l] = k >= k0 && k < k1 && component ? ~NodeLaneBit(0) : 0;
  }
  return lanes;
}

}  // namespace

MPM_HOT_KERNEL void UpdateGridBlock(const Model& model, Real dt, const Vec3i& block,
                                    GridNode* nodes, const ColliderPoses* colliders) {
  const Vec3 g = dt * model.gravity;
  const NodeRow dv_gravity{g(0), g(1), g(2), 0, g(0), g(1), g(2), 0,
                           g(0), g(1), g(2), 0, g(0), g(1), g(2), 0};
  constexpr NodeLaneBit k1 = ~NodeLaneBit(0);
  constexpr NodeRowBits kXyz{k1, k1, k1, 0, k1, k1, k1, 0, k1, k1, k1, 0, k1, k1, k1, 0};
  const Vec3i n = model.resolution;
  const int bound = model.bound;

  // Momentum to velocity with gravity, a z row (4 nodes) at a time without branches. Nodes
  // without mass get v = 0 (their 1 / m is masked off); lane 3 keeps the mass.
  for (int r = 0; r < kBlockWidth * kBlockWidth; ++r) {
    Real* p = nodes[r * kBlockWidth].v;
    const NodeRow row = LoadRow(p);
    const NodeRow m = MassLanes(row);
    const NodeRowBits has_mass = !(m <= Real(0));
    const NodeRow v = row * (Real(1) / m) + dv_gravity;
    const NodeRowBits out = (reinterpret_cast<NodeRowBits>(v) & has_mass & kXyz) |
                            (reinterpret_cast<NodeRowBits>(row) & ~kXyz);
    StoreRow(p, reinterpret_cast<NodeRow>(out));
  }

  if (colliders && !colliders->empty())
    CollideBlock(model.colliders, colliders->grid, model.dx, block, nodes);

  // Walls: the slab of nodes within `bound` of each face, faces in the order x-, x+, y-,
  // y+, z-, z+, so a corner node gets its walls in the documented order.
  const Vec3i origin = block * kBlockWidth;
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      int lo[3] = {0, 0, 0}, hi[3] = {kBlockWidth, kBlockWidth, kBlockWidth};
      if (side == 0) {
        hi[a] = std::min(kBlockWidth, bound - origin(a));  // idx < bound
      } else {
        lo[a] = std::max(0, n(a) - bound + 1 - origin(a));  // idx > n - bound
      }
      if (lo[a] >= hi[a]) continue;
      const Wall& wall = model.walls[2 * a + side];
      const Real sign = side == 0 ? Real(1) : Real(-1);
      if (wall.friction > 0) {
        for (int i = lo[0]; i < hi[0]; ++i)
          for (int j = lo[1]; j < hi[1]; ++j)
            for (int k = lo[2]; k < hi[2]; ++k)
              ApplyWall(wall, a, sign, nodes[NodeInBlock(i, j, k)].v);
        continue;
      }
      // Without friction a wall only zeroes components: a z row at a time, masked to the
      // slab's nodes, exactly as ApplyWall.
      const NodeRowBits lanes = FrictionlessWallLanes(wall.behavior, a, lo[2], hi[2]);
      for (int i = lo[0]; i < hi[0]; ++i)
        for (int j = lo[1]; j < hi[1]; ++j) {
          Real* p = nodes[NodeInBlock(i, j, 0)].v;
          const NodeRow row = LoadRow(p);
          NodeRowBits zero = lanes;
          if (wall.behavior == WallBehavior::kSeparate) zero &= !(sign * row >= Real(0));
          StoreRow(p, reinterpret_cast<NodeRow>(reinterpret_cast<NodeRowBits>(row) & ~zero));
        }
    }
}

void UpdateGrid(const Model& model, Real dt, SparseGrid* grid, const ColliderPoses* colliders) {
  const int num_blocks = grid->num_blocks();
#pragma omp parallel for schedule(static)
  for (int slot = 0; slot < num_blocks; ++slot)
    UpdateGridBlock(model, dt, grid->block_coord(slot), grid->block_nodes(slot), colliders);
}

}  // namespace mpm
