// The generalized winding number of a triangle mesh (Jacobson, Kavan and Sorkine-Hornung 2013,
// "Robust inside-outside segmentation using generalized winding numbers"):
//   w(p) = sum over triangles of Omega_t(p) / (4 pi),
// Omega_t the signed solid angle of triangle t seen from p (van Oosterom and Strackee 1983:
// tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a . b)|c| + (b . c)|a| + (c . a)|b|), a, b, c
// the corners minus p). For a closed outward-oriented mesh w = 1 inside and 0 outside; near a
// small hole it changes smoothly, so "inside = w > 0.5" still segments an almost closed mesh.
//
// Method (Barill, Dickson, Schmidt, Levin and Jacobson 2018, "Fast winding numbers for soups
// and clouds", section 3.2): a bounding volume hierarchy over the triangles (median splits, up
// to 8 triangles a leaf). A node whose expansion centre c (area-weighted centroid) is farther
// than kFarFieldBeta * r from p (r: the farthest corner from c) contributes the Taylor
// expansion of the solid-angle integrand g(x) = (x - p) / (4 pi |x - p|^3) about c to second
// order: N . g(c) + tr(J(c) M) + (1/2) sum_ijk C_ijk d_j d_k g_i(c) (J = grad g), with N the
// sum of the triangles' area vectors, M = sum (centroid - c) area_vector^T and C_ijk =
// sum n_i int (x - c)_j (x - c)_k dA (exact per-triangle moments). Nearer nodes are opened and
// leaves are summed exactly. The truncation error is of order (r / |p - c|)^3 of a node's
// share; measured against Exact() on bunny.obj (69k triangles, 2000 points in, around and
// within 3 mm of it; tests/geometry/winding_number_test.cc) it is at most 7e-3 and 1.3e-3 on
// average, far from the 0.5 threshold. A query costs O(log T) nodes plus the near triangles:
// the 166k lattice points of the bunny at 1.5x and spacing 1/256 take about 0.3 s on 2 cores.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/types.h"
#include "geometry/tri_mesh.h"

namespace mpm {

// w(p) by the exact sum over the triangles of `mesh` with three distinct in-range indices,
// O(T), without building a hierarchy: for a few queries on a large mesh.
double ExactWindingNumber(const TriMesh& mesh, const Vec3d& p);

class WindingNumber {
 public:
  // Far-field opening criterion: expand a node when |p - c| > kFarFieldBeta * r (Barill: 2).
  static constexpr double kFarFieldBeta = 2.0;

  // Builds the hierarchy over the triangles of `mesh` with three distinct in-range indices
  // (others are skipped). The mesh is copied; it need not outlive this object.
  explicit WindingNumber(const TriMesh& mesh);

  // w(p) by the hierarchy (see above). Thread-safe (const, no mutable state).
  double operator()(const Vec3d& p) const;
  // w(p) by the exact sum over all triangles, O(T): the reference for tests.
  double Exact(const Vec3d& p) const;

  // Bounds of the triangles' corners (empty for no triangles).
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  std::size_t triangles() const { return corners_.size() / 3; }

 private:
  struct Node {
    Vec3d centre = Vec3d::Zero();                      // expansion centre c
    double radius = 0;                                 // farthest corner from c
    Vec3d area_normal = Vec3d::Zero();                 // N
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();  // M
    Eigen::Matrix3d second[3] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                 Eigen::Matrix3d::Zero()};  // C_i = (C_ijk)_jk
    Vec3d second_u = Vec3d::Zero();                         // u_k = sum_i C_iik
    Vec3d second_t = Vec3d::Zero();                         // t_i = tr C_i
    int begin = 0, end = 0;                                 // triangle range
    int left = -1, right = -1;                              // children, -1 for a leaf
  };

  int Build(std::vector<int>* order, int begin, int end, const std::vector<Vec3d>& centroids);
  double LeafSum(const Node& node, const Vec3d& p) const;

  std::vector<Vec3d> corners_;  // 3 per triangle, in hierarchy order
  std::vector<Node> nodes_;     // nodes_[0] is the root (when there are triangles)
  Eigen::AlignedBox3d bounds_;
};

}  // namespace mpm
