#include "surface/anisotropy.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace mpm {
namespace {

constexpr int kMaxCellsPerAxis = 128;  // neighbour grid: cells of at least R, at most this many

}  // namespace

void AnisotropyEstimator::Estimate(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                                   double support, std::vector<Ellipsoid>* out) {
  const bool all = indices.empty();
  const std::size_t n = all ? positions.size() : indices.size();
  x_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions[all ? i : indices[i]];
    x_.push_back(p.allFinite() ? p : Vec3::Zero());
  }
  out->resize(n);
  if (n == 0) return;
  // Neighbour grid over the particles' bounds: cells of at least R, so 3^3 cells hold every
  // neighbour within R.
  Eigen::Vector3d lo = x_[0].cast<double>(), hi = lo;
  for (const Vec3& p : x_) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const double cell = std::max(support, (hi - lo).maxCoeff() / kMaxCellsPerAxis);
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a) dims(a) = static_cast<int>((hi(a) - lo(a)) / cell) + 1;
  auto cell_index = [&](const Eigen::Vector3i& c) {
    return (std::uint32_t(c(0)) * dims(1) + c(1)) * dims(2) + c(2);
  };
  auto cell_coord = [&](const Vec3& p) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c(a) = std::clamp(static_cast<int>((double(p(a)) - lo(a)) / cell), 0, dims(a) - 1);
    return c;
  };
  const std::size_t cells = std::size_t(dims.prod());
  cell_begin_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of_[i] = cell_index(cell_coord(x_[i]));
    ++cell_begin_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_begin_[c + 1] += cell_begin_[c];
  by_cell_.resize(n);
  {
    std::vector<std::uint32_t> next(cell_begin_.begin(), cell_begin_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) by_cell_[next[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  const double r2 = support * support;
  const double stretch_floor = 1 / kMaxStretch;
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xi = x_[i].cast<double>();
    const Eigen::Vector3i ci = cell_coord(x_[i]);
    // Weighted mean and covariance of the neighbours (the particle itself included).
    double wsum = 0;
    int neighbours = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3i c = ci + Eigen::Vector3i(dx, dy, dz);
          if ((c.array() < 0).any() || (c.array() >= dims.array()).any()) continue;
          const std::uint32_t k = cell_index(c);
          for (std::uint32_t q = cell_begin_[k]; q < cell_begin_[k + 1]; ++q) {
            const Eigen::Vector3d d = x_[by_cell_[q]].cast<double>() - xi;
            const double d2 = d.squaredNorm();
            if (d2 >= r2) continue;
            const double t = std::sqrt(d2 / r2);
            const double w = 1 - t * t * t;
            wsum += w;
            mean += w * d;
            second += w * d * d.transpose();
            neighbours += by_cell_[q] != i;
          }
        }
    Eigen::Vector3d radius = Eigen::Vector3d::Constant(support);
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
    if (neighbours >= kMinNeighbours && wsum > 0) {
      mean /= wsum;
      const Eigen::Matrix3d cov = second / wsum - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      const Eigen::Vector3d s = eig.eigenvalues().cwiseMax(0.0);  // ascending
      const double s1 = s(2);
      if (s1 > 0) {
        Eigen::Vector3d k = (s / s1).cwiseMax(stretch_floor);
        const double geo = std::cbrt(k(0) * k(1) * k(2));
        radius = support * k / geo;
        axes = eig.eigenvectors();
      }
    }
    // G = Q diag(1 / radius) Q^T; reach along axis a: |row a of Q diag(radius)|.
    const Eigen::Matrix3d g = axes * radius.cwiseInverse().asDiagonal() * axes.transpose();
    Ellipsoid& e = (*out)[i];
    e.g = {float(g(0, 0)), float(g(0, 1)), float(g(0, 2)), float(g(1, 1)), float(g(1, 2)), float(g(2, 2))};
    e.det = float(1 / (radius(0) * radius(1) * radius(2)));
    const Eigen::Matrix3d m = axes * radius.asDiagonal();
    for (int a = 0; a < 3; ++a) e.reach[a] = float(m.row(a).norm());
  }
}

}  // namespace mpm
