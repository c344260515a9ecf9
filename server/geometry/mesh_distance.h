// The narrow-band signed distance field of a triangle mesh on a DistanceGrid (core/
// distance_grid.h), the shape of a mesh collider. Negative inside, metres.
//
// Lattice: spacing h, origin at the mesh's bounds.min() minus pad and bricks enough to reach
// bounds.max() plus pad on every axis, pad = max(band, one brick = kBrick h).
//
// Values:
// - Band points: a brick is a candidate when it meets some triangle's bounding box grown by
//   `band` (of the mesh or of its caps, below). At each point of a candidate brick d is the
//   exact distance to the nearest triangle (TriangleBvh: Ericson's closest point), clamped to
//   band. A candidate with some d < band stores all its points as -d where the generalized
//   winding number w of the mesh is > 1/2, else +d (so points with d >= band read +-band with
//   the sign of w). Every other brick is sign-only: the sign of w at its local point
//   (kBrick / 2, kBrick / 2, kBrick / 2).
// - Signs without a winding query per point (exact, open meshes included): BoundaryCaps
//   (boundary_caps.h) closes the mesh into a 2-cycle mesh + C, whose winding number n is an
//   integer, constant on each region of space away from mesh + C, and w = n - w_C. The regions
//   are the connected components (union-find) of the lattice points of candidate bricks and
//   the other bricks (all of whose points are >= band from mesh + C), joined along lattice
//   edges p-q whose clearances (distance to mesh + C) sum to more than h, so that the edge
//   cannot meet mesh + C. One winding query per region, at its point of largest clearance
//   (n = round(w + w_C) there; the exact sum for up to 16 regions, else the hierarchy), gives
//   n; then a point is inside where n - w_C > 1/2, where |w_C| <= area(C) / (4 pi clearance^2)
//   lets n >= 1 decide alone, and w_C (the caps' hierarchy) is evaluated only near the caps.
//   A closed mesh has no caps: one query per region, none per point.
//
// Determinism: every value is a pure function of the arguments, the same for any thread count
// (bricks are computed independently, each by one thread in a fixed order).
//
// Interrupts: `cancelled` (may be empty) is asked before each slab of kMeshDistanceSlabBricks
// candidate bricks (distances, then signs) and before the regions; when it answers true the
// call returns CANCELLED with *out empty.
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
// Cost: O(T log T) to build the nearest-triangle hierarchies of mesh and caps, then per point of
// a candidate brick one nearest-triangle query on each (O(log T) plus the near triangles), a
// union-find pass, one winding query per region and a caps winding query near the caps.
Status BuildMeshDistance(const TriMesh& mesh, Real h, Real band, const CancelFn& cancelled,
                         DistanceGrid* out);

// Bytes of the lattice arrays BuildMeshDistance allocates for a mesh with these bounds (m) and
// surface area (m^2), at least the result's bytes(): per brick of the lattice 16 (brick_index,
// candidate list, union-find), per point of an upper estimate of the candidate bricks 16
// (distance, clearance, union-find, result): the bricks within r = band + the brick diagonal
// (8 h sqrt 3) of the surface, the shell volume 2 r area + 4/3 pi r^3 over a brick's (8 h)^3,
// capped at all bricks. An estimate, not a bound: candidates are found through triangles'
// bounding boxes, so long oblique triangles and large caps add some. Not counted: the
// hierarchies, O(T) (about 150 bytes a triangle). For admission before any work; 0 for empty
// bounds or invalid h, band.
std::size_t EstimateMeshDistanceBytes(const Eigen::AlignedBox3d& bounds, double area, Real h,
                                      Real band);

}  // namespace mpm
