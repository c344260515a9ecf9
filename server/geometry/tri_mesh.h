// An indexed triangle mesh in double precision, and the checks that decide what can be done
// with it (volume fill needs a closed mesh; surface and vertex sampling do not).
//
// This is our own type: the assimp wrapper (mesh_loader.h) converts into it and no assimp type
// appears in any header here. Units are the file's (the scene scales and places the mesh).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/types.h"

namespace mpm {

struct TriMesh {
  std::vector<Vec3d> vertices;             // positions (V x 3)
  std::vector<Eigen::Vector3i> triangles;  // vertex indices (T x 3); counter-clockwise seen from
                                           // outside, so (b - a) x (c - a) points outward
};

// True when triangle t has three distinct vertex indices in [0, vertex_count): the triangles
// every query structure (winding numbers, nearest-triangle hierarchy) and CheckMesh use.
inline bool ValidTriangle(const Eigen::Vector3i& t, std::size_t vertex_count) {
  const auto n = static_cast<long long>(vertex_count);
  return (t.array() >= 0).all() && (t.cast<long long>().array() < n).all() && t(0) != t(1) &&
         t(1) != t(2) && t(2) != t(0);
}

// The corners of the valid triangles of `mesh` (3 per triangle, in triangle order) and each
// triangle's centroid: what the hierarchies over triangles are built from.
struct TriangleCorners {
  std::vector<Vec3d> corners;
  std::vector<Vec3d> centroids;
};
TriangleCorners ValidTriangleCorners(const TriMesh& mesh);

// Reorders (*order)[begin, end) (triangle indices into `centroids`) so that its first half
// precedes its second along the longest axis of those centroids' bounds (nth_element, ties by
// index: the same hierarchy on every run); returns the middle, begin + (end - begin) / 2.
int MedianSplit(std::vector<int>* order, int begin, int end, const std::vector<Vec3d>& centroids);

// The identity permutation 0 .. count - 1: the start of a hierarchy's triangle order.
std::vector<int> IdentityOrder(int count);
// `corners` (3 per triangle) in `order` (a permutation of the triangles): each hierarchy leaf's
// triangles then lie together.
std::vector<Vec3d> CornersInOrder(const std::vector<Vec3d>& corners, const std::vector<int>& order);

// What CheckMesh found. Edges are unordered vertex pairs over the non-degenerate-by-index
// triangles; an edge used by one triangle is a boundary edge, by three or more non-manifold.
struct MeshCheck {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  // Triangles with a repeated or out-of-range vertex index (these are skipped by every other
  // count) or with zero area (|(b - a) x (c - a)| <= 1e-12 * longest edge^2; these still count
  // as edges).
  std::size_t degenerate_triangles = 0;
  std::size_t boundary_edges = 0;
  std::size_t non_manifold_edges = 0;
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  Eigen::AlignedBox3d bounds;  // of all vertices, referenced or not; empty for no vertices
  // Divergence theorem: sum over triangles of (a - o) . ((b - o) x (c - o)) / 6. Positive for
  // an outward-oriented closed mesh, for which o (the centre of `bounds`, for precision) does
  // not matter. For an open mesh o is the mean of the boundary edges' end points: the volume
  // of the mesh with its holes closed by fans to o, exact for one planar hole and close for
  // holes in about one plane (bunny.obj's base).
  double signed_volume = 0;
  double area = 0;        // total triangle area
  std::size_t edges = 0;  // distinct edges (all of them, boundary and non-manifold included)
};

// Counts and measures `mesh`. O(V + T) time and memory (one hash map entry per edge).
MeshCheck CheckMesh(const TriMesh& mesh);

}  // namespace mpm
