// The narrow-band signed distance field of a triangle mesh on a DistanceGrid (core/
// distance_grid.h), the shape of a mesh collider. Negative inside, metres.
//
// Lattice: spacing h, origin at the mesh's bounds.min() minus pad and bricks enough to reach
// bounds.max() plus pad on every axis, pad = max(band, one brick = kBrick h).
//
// Values:
// - Band points: a lattice point is a candidate when it lies in some triangle's bounding box
//   grown by `band` (rasterised per brick). Its distance d is the exact distance to the nearest
//   triangle (TriangleBvh: Ericson's closest point on the triangle), clamped to band. A brick
//   holding a candidate with d < band stores all its points: -d where the generalized winding
//   number w (WindingNumber, Barill et al.'s hierarchy) is > 1/2, else +d; its points with
//   d >= band read -band or +band by the same test.
// - Every other brick is sign-only. Such bricks are grouped in connected components (6-
//   neighbours, never through a stored brick); a component is kInside where w > 1/2 at the
//   centre of its first brick (lowest brick index), else kOutside. Sound for closed meshes (no
//   surface passes within band - h sqrt(3) / 2 > 0 of a sign-only brick, so w is constant on
//   a component); for open meshes w varies smoothly away from the surface and the component
//   takes its value at one place.
//
// Determinism: every value is a pure function of the arguments, the same for any thread count
// (bricks are computed independently, each by one thread in a fixed order).
//
// Interrupts: `cancelled` (may be empty) is asked before each slab of kMeshDistanceSlabBricks
// candidate bricks and before the sign-only pass; when it answers true the call returns
// CANCELLED with *out empty.
#pragma once

#include <cstddef>

#include <Eigen/Geometry>

#include "base/cancel.h"
#include "base/status.h"
#include "core/distance_grid.h"
#include "core/types.h"
#include "geometry/tri_mesh.h"

namespace mpm {

// Candidate bricks per slab between two interrupt checks (64 x 512 points).
inline constexpr int kMeshDistanceSlabBricks = 64;

// Builds the signed distance field of `mesh` (coordinates in metres, already in the frame the
// field is sampled in) on a lattice of spacing h (see above), |phi| <= band. Replaces *out.
// Errors: INVALID_ARGUMENT when h or band is not finite, h <= 0, band < h, or the mesh has no
// valid triangle (three distinct in-range indices) or a non-finite vertex; RESOURCE_EXHAUSTED
// when the lattice has more than 2^31 bricks or the band more than 2^31 values (int32
// indices); CANCELLED. On error *out is empty.
// Cost: O(T log T) to build the two hierarchies, then per band point one nearest-triangle and
// one winding-number query (each O(log T) plus the near triangles).
Status BuildMeshDistance(const TriMesh& mesh, Real h, Real band, const CancelFn& cancelled,
                         DistanceGrid* out);

// Peak bytes of the lattice arrays BuildMeshDistance allocates for a mesh with these bounds
// (m) and surface area (m^2), at least the result's bytes(): brick_index for the whole lattice
// plus twice (the bricks' per-slab copies, then the result) an upper estimate of the stored
// bricks: those within r = band + the brick diagonal (8 h sqrt 3) of the surface, counted as
// the volume 2 r area + 4/3 pi r^3 of that shell over a brick's (8 h)^3, capped at all bricks.
// Not counted: the two hierarchies, O(T) (about 300 bytes a triangle). For admission before
// any work; 0 for empty bounds or invalid h, band.
std::size_t EstimateMeshDistanceBytes(const Eigen::AlignedBox3d& bounds, double area, Real h,
                                      Real band);

}  // namespace mpm
