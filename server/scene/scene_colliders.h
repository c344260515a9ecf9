// A scene's colliders (mpm.v1.Collider) as the engine's (core/collider.h), and the signed
// distance fields of mesh colliders.
#pragma once

#include <string>

#include "base/cancel.h"
#include "base/status.h"
#include "core/collider.h"
#include "geometry/tri_mesh.h"
#include "mpm/v1/scene.pb.h"

namespace mpm {

// A mesh collider's field: lattice spacing and band, in cells of the simulation grid (dx).
inline constexpr double kColliderFieldSpacingCells = 0.5;
inline constexpr double kColliderFieldBandCells = 3;

// The engine's collider for validated scene collider `c`: shape frame and sizes (scale folded
// into them: a box's scale_xyz into its size, a sphere's uniform scale into its radius, a
// cylinder's x = z scale into its radius and y scale into its height), rest pose, contact,
// motion, centre and rest bounds. A mesh collider needs its placed mesh (ColliderMesh) for its
// bounds; its field is left empty (BuildColliderField).
Collider ToCollider(const v1::Collider& c, const TriMesh* placed_mesh);

// The mesh of mesh collider `c` in world coordinates at time 0: `mesh` (file units) under
// c.transform (fit included; a mirroring transform flips the triangles back outward).
TriMesh PlaceColliderMesh(const v1::Collider& c, TriMesh mesh);

// Builds *collider's DistanceGrid from its placed mesh for a grid of cell size dx (m):
// spacing kColliderFieldSpacingCells dx, band kColliderFieldBandCells dx. CANCELLED when
// `cancelled` answers true.
Status BuildColliderField(const TriMesh& placed_mesh, double dx, const CancelFn& cancelled,
                          Collider* collider);

// Bytes BuildColliderField will hold for a placed mesh with these bounds and area, for
// admission before any work.
std::size_t EstimateColliderFieldBytes(const Eigen::AlignedBox3d& bounds, double area, double dx);

}  // namespace mpm
