#include "core/grid_update.h"

#include <algorithm>

namespace mpm {

void ApplyWall(const Wall& wall, const Vec3& normal, Vec3* v) {
  if (wall.behavior == WallBehavior::kSticky) {
    v->setZero();
    return;
  }
  const Real vn = normal.dot(*v);
  if (wall.behavior == WallBehavior::kSeparate && vn >= 0) return;
  Vec3 vt = *v - vn * normal;
  if (wall.friction > 0) {
    const Real vt_norm = vt.norm();
    const Real scale = vt_norm > 0 ? std::max(Real(0), 1 - wall.friction * std::abs(vn) / vt_norm)
                                   : Real(0);
    vt *= scale;
  }
  *v = vt;
}

void UpdateGrid(const Model& model, Real dt, SparseGrid* grid) {
  const Vec3 dv_gravity = dt * model.gravity;
  const Vec3i n = model.resolution;
  const int bound = model.bound;
  const int num_blocks = grid->num_blocks();

#pragma omp parallel for schedule(static)
  for (int slot = 0; slot < num_blocks; ++slot) {
    GridNode* nodes = grid->block_nodes(slot);
    const Vec3i origin = grid->block_coord(slot) * kBlockWidth;
    // Most blocks have no node within `bound` of a face: no wall tests for them.
    bool near_wall = false;
    for (int a = 0; a < 3; ++a)
      near_wall = near_wall || origin(a) < bound || origin(a) + kBlockWidth - 1 > n(a) - bound;
    for (int i = 0; i < kBlockWidth; ++i)
      for (int j = 0; j < kBlockWidth; ++j)
        for (int k = 0; k < kBlockWidth; ++k) {
          GridNode& node = nodes[NodeInBlock(i, j, k)];
          if (node.m <= 0) {
            node.v[0] = node.v[1] = node.v[2] = 0;
            continue;
          }
          const Real inv_m = 1 / node.m;
          Vec3 v = Vec3(node.v[0], node.v[1], node.v[2]) * inv_m + dv_gravity;
          if (near_wall) {
            const Vec3i idx = origin + Vec3i(i, j, k);
            for (int a = 0; a < 3; ++a) {
              if (idx(a) < bound) ApplyWall(model.walls[2 * a], Vec3::Unit(a), &v);
              if (idx(a) > n(a) - bound) ApplyWall(model.walls[2 * a + 1], -Vec3::Unit(a), &v);
            }
          }
          node.v[0] = v(0);
          node.v[1] = v(1);
          node.v[2] = v(2);
        }
  }
}

}  // namespace mpm
