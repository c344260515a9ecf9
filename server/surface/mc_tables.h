// Marching cubes case table, generated at first use from the cube's geometry (no copied table).
//
// Cell corners: corner c in [0, 8) sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1) in (x, y,
// z); the case index has bit c set when corner c is inside (rho >= iso). Cell edges: edge e in
// [0, 12) runs along axis a = e / 4 from the corner whose other two coordinates (in increasing
// axis order) are (e & 1, (e >> 1) & 1) and whose a-coordinate is 0.
//
// Ambiguous faces (inside corners on one diagonal, outside on the other) are always resolved
// by the same rule from the face's own four signs: the inside corners are separated (the
// outside is joined across the face). Both cells sharing a face see the same signs and
// therefore draw the same segments on it, so the surface has no cracks and is closed and
// manifold. Each face segment is oriented so that the triangles are counter-clockwise seen
// from the outside (lower density); the segments of a cell chain into polygons, each
// triangulated with no diagonal between two vertices on a common face (such a diagonal would
// lie in the face and could coincide with the neighbour's), shortest diagonals first.
#pragma once

#include <array>
#include <cstdint>

namespace mpm {

struct McTables {
  static constexpr int kMaxTriangles = 5;  // per case (the generator checks it)
  // Node offset (x, y, z) of the start of edge e, and its axis.
  std::array<std::array<std::uint8_t, 3>, 12> edge_origin;
  std::array<std::uint8_t, 12> edge_axis;
  // Per case: triangle count and 3 edge indices per triangle, counter-clockwise from outside.
  std::array<std::uint8_t, 256> num_triangles;
  std::array<std::array<std::array<std::uint8_t, 3>, kMaxTriangles>, 256> triangles;
  int max_triangles = 0;  // largest num_triangles over all cases
};

// The table, built once (thread-safe) on first call.
const McTables& MarchingCubesTables();

}  // namespace mpm
