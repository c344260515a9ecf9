// Grid update (seed section 2.2): momentum to velocity, gravity, walls.
#pragma once

#include "core/collider.h"
#include "core/model.h"
#include "core/sparse_grid.h"

namespace mpm {

// Applies one wall to a node velocity `v` (m/s, 3 Reals). The wall's unit normal, pointing into
// the domain, is n = sign e_axis (sign +1 or -1). kSeparate is the seed's v - n min(n.v, 0)
// (seed 2.2, eq. 6); kSlip removes the normal component whatever its sign; kSticky zeroes v.
// When a normal component is removed, Coulomb friction reduces the tangential speed by
// friction * |removed normal speed|, never past zero. A zero v stays zero under every wall.
void ApplyWall(const Wall& wall, int axis, Real sign, Real v[3]);

// For every allocated node with mass: v = mv / m + dt g (seed 2.2 (1)); nodes within
// `colliders` (the substep's poses of model.colliders, or null for none) then act on nodes
// inside them (collider_contact.h); nodes within model.bound cells of a face then get that
// face's wall (corner nodes get each of theirs, in the order x, y, z). Nodes without mass get
// v = 0. Overwrites GridNode::v with velocity.
void UpdateGrid(const Model& model, Real dt, SparseGrid* grid,
                const ColliderPoses* colliders = nullptr);

// UpdateGrid for the kBlockNodes nodes of the grid block at block coordinate `block`.
void UpdateGridBlock(const Model& model, Real dt, const Vec3i& block, GridNode* nodes,
                     const ColliderPoses* colliders = nullptr);

}  // namespace mpm
