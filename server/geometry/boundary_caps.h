// Caps that close a triangle mesh: triangles C such that mesh + C is a 2-cycle (every edge
// used as often in one direction as in the other), so that its winding number is an integer
// at every point off mesh + C. Then, the winding number being a sum over triangles,
//   w_mesh(p) = w_{mesh + C}(p) - w_C(p),
// an integer that is constant on each connected region of space away from mesh + C, minus the
// winding number of the (usually small) caps. mesh_distance.h signs its band with this.
//
// Construction: each edge's net use (a -> b counted +1, b -> a -1) over the triangles with
// three distinct in-range indices; every edge of net k != 0 gets |k| triangles (b, a, o)
// (reversed), a fan to the mean o of the vertices of its connected set of such edges (a hole's
// rim). The net edges form a 1-cycle (the boundary of a 2-chain), so the fans' edges to o
// balance too. A closed, consistently oriented mesh gets no caps.
#pragma once

#include "geometry/tri_mesh.h"

namespace mpm {

// The caps of `mesh` as a mesh of their own (its vertices: the rim vertices used, then one
// fan centre per rim). Deterministic: edges in order of (smaller, larger) vertex index.
TriMesh BoundaryCaps(const TriMesh& mesh);

}  // namespace mpm
