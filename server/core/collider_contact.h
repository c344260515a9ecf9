// Colliders in the substep (core/collider.h): their contact on grid nodes in the grid update,
// and the particle-level projection after G2P.
#pragma once

#include <cstdint>
#include <vector>

#include "core/collider.h"
#include "core/sparse_grid.h"

namespace mpm {

// For the kBlockNodes nodes (velocities, after gravity) of the grid block at block coordinate
// `block` on a grid of cell size dx (m): each node with mass inside a collider (signed distance
// < 0, <= 0 for kSticky) gets its contact rule (ApplyContact) on its velocity relative to the
// collider's there, colliders in scene order. Blocks outside every collider's bounds are left
// as they are after one box test per collider.
void CollideBlock(const std::vector<Collider>& colliders, const std::vector<ColliderPose>& poses,
                  Real dx, const Vec3i& block, GridNode* nodes);

// Bit c set when collider c may hold a point of `box` (ColliderMayTouch); colliders from the
// 64th on always count as near.
std::uint64_t NearColliders(const std::vector<Collider>& colliders,
                            const std::vector<ColliderPose>& poses,
                            const Eigen::AlignedBox<Real, 3>& box);

// Moves the particle at *x (m) that ended a substep inside a collider back onto its surface
// (along the outward normal by the depth), colliders in scene order (those of `near` only,
// NearColliders of a box holding x), and removes from *v the part of its velocity relative to
// the collider that points into it (all of it for kSticky).
void ProjectOutOfColliders(const std::vector<Collider>& colliders,
                           const std::vector<ColliderPose>& poses, std::uint64_t near, Vec3* x,
                           Vec3* v);

}  // namespace mpm
