#include "geometry/triangle_bvh.h"

#include <algorithm>

namespace mpm {

Vec3d ClosestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  // Ericson 5.1.5: find the Voronoi region of p by barycentric sign tests.
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return a + v * ab;
  }
  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return b + w * (c - b);
  }
  // Inside the face. A degenerate triangle that reaches here has va + vb + vc == 0: it is a
  // segment or a point, whose regions above caught every p, except for round-off; take a.
  const double sum = va + vb + vc;
  if (!(sum > 0)) return a;
  const double v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

TriangleBvh::TriangleBvh(const TriMesh& mesh) {
  // Named members, not a structured binding: clang 14 cannot capture those in OpenMP regions.
  const TriangleCorners valid = ValidTriangleCorners(mesh);
  const std::vector<Vec3d>& corners = valid.corners;
  const std::vector<Vec3d>& centroids = valid.centroids;
  const int count = static_cast<int>(centroids.size());
  if (count == 0) return;
  std::vector<int> order = IdentityOrder(count);
  nodes_.reserve(2 * (count / kLeafSize + 1));
  // Median splits first, then the corners in hierarchy order (each leaf's contiguous).
  Build(&order, 0, count, centroids);
  corners_ = CornersInOrder(corners, order);
  // Boxes bottom-up: children follow their parent in depth-first order.
  for (std::size_t n = nodes_.size(); n-- > 0;) {
    Node& node = nodes_[n];
    if (node.right < 0) {
      for (int i = 3 * node.begin; i < 3 * node.end; ++i) node.box.extend(corners_[i]);
    } else {
      node.box = nodes_[n + 1].box.merged(nodes_[node.right].box);
    }
  }
}

void TriangleBvh::Build(std::vector<int>* order, int begin, int end,
                        const std::vector<Vec3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[index].begin = begin;
  nodes_[index].end = end;
  if (end - begin <= kLeafSize) return;
  const int middle = MedianSplit(order, begin, end, centroids);
  Build(order, begin, middle, centroids);
  nodes_[index].right = static_cast<int>(nodes_.size());
  Build(order, middle, end, centroids);
}

double TriangleBvh::TriangleDistance2(const Vec3d& p, int t) const {
  const Vec3d* c = &corners_[3 * std::size_t(t)];
  return (ClosestPointOnTriangle(p, c[0], c[1], c[2]) - p).squaredNorm();
}

namespace {

double BoxDistance2(const Eigen::AlignedBox3d& box, const Vec3d& p) {
  const Vec3d d = (box.min() - p).cwiseMax(p - box.max()).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace

double TriangleBvh::NearestDistance2(const Vec3d& p, double max_distance2, int* triangle) const {
  double best = max_distance2;
  *triangle = -1;
  if (nodes_.empty() || BoxDistance2(nodes_[0].box, p) >= best) return best;
  // Pending nodes with their box distances; a node is opened only if still nearer than best.
  struct Entry {
    int node;
    double distance2;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {0, 0.0};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.distance2 >= best) continue;
    const Node& node = nodes_[e.node];
    if (node.right < 0) {
      for (int t = node.begin; t < node.end; ++t) {
        const double d2 = TriangleDistance2(p, t);
        if (d2 < best) {
          best = d2;
          *triangle = t;
        }
      }
      continue;
    }
    const int left = e.node + 1, right = node.right;
    const double dl = BoxDistance2(nodes_[left].box, p), dr = BoxDistance2(nodes_[right].box, p);
    // Push the farther child first so that the nearer one is searched first.
    if (dl <= dr) {
      if (dr < best) stack[top++] = {right, dr};
      if (dl < best) stack[top++] = {left, dl};
    } else {
      if (dl < best) stack[top++] = {left, dl};
      if (dr < best) stack[top++] = {right, dr};
    }
  }
  return best;
}

}  // namespace mpm
