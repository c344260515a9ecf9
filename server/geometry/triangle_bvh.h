// Nearest-triangle queries on a triangle mesh: a bounding volume hierarchy of axis-aligned
// boxes over the triangles (median splits along the longest axis of the centroids' bounds, up
// to kLeafSize triangles a leaf), searched depth-first, nearer child first, pruning every node
// whose box is no nearer than the best triangle so far. The closest point on one triangle is
// Ericson's (Real-Time Collision Detection, 2005, section 5.1.5: Voronoi regions of the
// corners, edges and face, no square roots).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/tri_mesh.h"

namespace mpm {

// The point of triangle (a, b, c) nearest to p (degenerate triangles included).
Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c);

class TriangleBvh {
 public:
  static constexpr int kLeafSize = 4;

  // Builds the hierarchy over the triangles of `mesh` with three distinct in-range indices
  // (others are skipped). The mesh is copied; it need not outlive this object. O(T log T).
  explicit TriangleBvh(const TriMesh& mesh);

  // The squared distance from p to the nearest triangle when it is below max_distance2, and
  // that triangle (an index of this hierarchy's order, for TriangleDistance2) in *triangle;
  // otherwise max_distance2 and -1. Thread-safe (const).
  double NearestDistance2(const Vec3d& p, double max_distance2, int* triangle) const;
  // The squared distance from p to triangle t of this hierarchy's order (0 <= t < triangles()):
  // a bound to pass as max_distance2 for a point near the one that found t.
  double TriangleDistance2(const Vec3d& p, int t) const;

  std::size_t triangles() const { return corners_.size() / 3; }

 private:
  struct Node {
    Eigen::AlignedBox3d box;   // of its triangles' corners
    int begin = 0, end = 0;    // triangle range (hierarchy order)
    int right = -1;            // right child (the left one is the next node); -1 for a leaf
  };

  void Build(std::vector<int>* order, int begin, int end, const std::vector<Vec3d>& centroids);

  std::vector<Vec3d> corners_;  // 3 per triangle, in hierarchy order
  std::vector<Node> nodes_;     // depth-first; nodes_[0] is the root (when there are triangles)
};

}  // namespace mpm
