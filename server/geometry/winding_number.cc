#include "geometry/winding_number.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mpm {
namespace {

constexpr int kLeafSize = 8;
constexpr double kInvFourPi = 0.25 / std::numbers::pi;

// Signed solid angle of triangle (a, b, c) seen from p, van Oosterom-Strackee.
double SolidAngle(const Vec3d& a0, const Vec3d& b0, const Vec3d& c0, const Vec3d& p) {
  const Vec3d a = a0 - p, b = b0 - p, c = c0 - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2 * std::atan2(numerator, denominator);
}

}  // namespace

double ExactWindingNumber(const TriMesh& mesh, const Vec3d& p) {
  double sum = 0;
  for (const Eigen::Vector3i& t : mesh.triangles)
    if (ValidTriangle(t, mesh.vertices.size()))
      sum += SolidAngle(mesh.vertices[t(0)], mesh.vertices[t(1)], mesh.vertices[t(2)], p);
  return sum * kInvFourPi;
}

WindingNumber::WindingNumber(const TriMesh& mesh) {
  // Keep the triangles with three distinct in-range indices. Named members, not a structured binding: clang 14 cannot capture those in OpenMP regions.
  const TriangleCorners valid = ValidTriangleCorners(mesh);
  const std::vector<Vec3d>& corners = valid.corners;
  const std::vector<Vec3d>& centroids = valid.centroids;
  const int count = static_cast<int>(centroids.size());
  if (count == 0) return;
  for (const Vec3d& c : corners) bounds_.extend(c);
  std::vector<int> order = IdentityOrder(count);
  nodes_.reserve(2 * (count / kLeafSize + 1));
  Build(&order, 0, count, centroids);
  // Store the corners in hierarchy order so that each leaf's triangles are contiguous.
  corners_ = CornersInOrder(corners, order);
  // Expansion terms of each node from its triangles (nodes independent: in parallel, the same
  // values on any thread count).
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    Node& node = nodes_[n];
    double area_sum = 0;
    Vec3d weighted = Vec3d::Zero();
    for (int t = node.begin; t < node.end; ++t) {
      const Vec3d& a = corners_[3 * t];
      const Vec3d area_normal = 0.5 * (corners_[3 * t + 1] - a).cross(corners_[3 * t + 2] - a);
      const double area = area_normal.norm();
      area_sum += area;
      weighted += area * centroids[order[t]];
      node.area_normal += area_normal;
    }
    if (area_sum > 0) {
      node.centre = weighted / area_sum;
    } else {
      for (int t = node.begin; t < node.end; ++t) node.centre += centroids[order[t]];
      node.centre /= node.end - node.begin;
    }
    for (int t = node.begin; t < node.end; ++t) {
      const Vec3d& a = corners_[3 * t];
      const Vec3d area_normal = 0.5 * (corners_[3 * t + 1] - a).cross(corners_[3 * t + 2] - a);
      const Vec3d offset = centroids[order[t]] - node.centre;
      node.moment += offset * area_normal.transpose();
      // int over t of (x - c)(x - c)^T dA / area = sum (v - m)(v - m)^T / 12 + (m - c)(m - c)^T.
      Eigen::Matrix3d spread = offset * offset.transpose();
      for (int c = 0; c < 3; ++c) {
        const Vec3d dv = corners_[3 * t + c] - centroids[order[t]];
        spread += dv * dv.transpose() / 12;
        node.radius = std::max(node.radius, (corners_[3 * t + c] - node.centre).norm());
      }
      for (int i = 0; i < 3; ++i) node.second[i] += area_normal(i) * spread;
    }
    for (int i = 0; i < 3; ++i) {
      node.second_u += node.second[i].row(i).transpose();
      node.second_t(i) = node.second[i].trace();
    }
  }
}

int WindingNumber::Build(std::vector<int>* order, int begin, int end,
                         const std::vector<Vec3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[index].begin = begin;
  nodes_[index].end = end;
  if (end - begin <= kLeafSize) return index;
  const int middle = MedianSplit(order, begin, end, centroids);
  const int left = Build(order, begin, middle, centroids);
  const int right = Build(order, middle, end, centroids);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

double WindingNumber::LeafSum(const Node& node, const Vec3d& p) const {
  double sum = 0;
  for (int t = node.begin; t < node.end; ++t)
    sum += SolidAngle(corners_[3 * t], corners_[3 * t + 1], corners_[3 * t + 2], p);
  return sum * kInvFourPi;
}

double WindingNumber::operator()(const Vec3d& p) const {
  if (nodes_.empty()) return 0;
  double w = 0;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const Vec3d r = node.centre - p;
    const double d2 = r.squaredNorm();
    if (d2 > kFarFieldBeta * kFarFieldBeta * node.radius * node.radius) {
      // Far: second-order expansion about the node's centre.
      const double inv_d = 1 / std::sqrt(d2), inv_d2 = inv_d * inv_d;
      const double inv_d3 = inv_d * inv_d2, inv_d5 = inv_d3 * inv_d2, inv_d7 = inv_d5 * inv_d2;
      const double order0 = node.area_normal.dot(r) * inv_d3;
      const double order1 = node.moment.trace() * inv_d3 - 3 * r.dot(node.moment * r) * inv_d5;
      const double rcr = r(0) * r.dot(node.second[0] * r) + r(1) * r.dot(node.second[1] * r) +
                         r(2) * r.dot(node.second[2] * r);
      const double order2 = 0.5 * (-3 * (2 * node.second_u.dot(r) + node.second_t.dot(r)) * inv_d5 +
                                   15 * rcr * inv_d7);
      w += kInvFourPi * (order0 + order1 + order2);
    } else if (node.left < 0) {
      w += LeafSum(node, p);
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return w;
}

double WindingNumber::Exact(const Vec3d& p) const {
  double sum = 0;
  for (std::size_t t = 0; t < triangles(); ++t)
    sum += SolidAngle(corners_[3 * t], corners_[3 * t + 1], corners_[3 * t + 2], p);
  return sum * kInvFourPi;
}

}  // namespace mpm
