// Anisotropic particle kernels (Yu and Turk 2013, "Reconstructing surfaces of particle-based
// fluids using anisotropic kernels"): each particle's kernel is stretched along the directions
// in which its neighbours spread and squeezed across them, so that thin sheets and one-particle
// jets keep their volume where an isotropic kernel wide enough to merge a splash would thin
// them out below the iso level.
//
// For particle p, its neighbours j within r = R (the isotropic support, m) give the weighted
// mean x_w = sum w_j x_j / sum w_j, w_j = 1 - (|x_j - x_p| / r)^3, and the covariance
// C = sum w_j (x_j - x_w)(x_j - x_w)^T / sum w_j with eigenvalues s1 >= s2 >= s3 and
// eigenvectors Q. Each s_k is raised to s1 / kMaxStretch; the ellipsoid's radii are
// R * s_k / (s1 s2 s3)^(1/3): the same volume as the isotropic kernel, so the splatted field
// stays a volume fraction. A particle with fewer than kMinNeighbours neighbours keeps the
// isotropic kernel (radius R). Positions are not moved (the paper's optional smoothing of
// particle centres is not applied).
//
// The kernel of p is then W_p(x) = det(G_p) K(|G_p (x - x_p)|), G_p = Q diag(1 / radius_k) Q^T,
// K(q) = 315 / (64 pi) (1 - q^2)^3 for q < 1 (unit integral).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.h"

namespace mpm {

struct Ellipsoid {
  std::array<float, 6> g;       // G, symmetric: xx, xy, xz, yy, yz, zz (1/m)
  float det = 0;                // det(G) (1/m^3)
  std::array<float, 3> reach;   // half extents of the support along x, y, z (m)
};

class AnisotropyEstimator {
 public:
  static constexpr double kMaxStretch = 2;  // largest ratio of radii (the paper's k_r is 4)
  static constexpr int kMinNeighbours = 2;  // fewer: isotropic (a line needs two)

  // Kernels of the particles positions[indices[i]] (all when `indices` is empty), support R
  // (m, > 0). Neighbours are searched among the same particles. Deterministic for any thread
  // count. Buffers are kept between calls.
  void Estimate(std::span<const Vec3> positions, std::span<const std::uint32_t> indices, double support,
                std::vector<Ellipsoid>* out);

 private:
  std::vector<Vec3> x_;                  // the particles considered, in input order
  std::vector<std::uint32_t> cell_of_;   // per particle: cell index
  std::vector<std::uint32_t> cell_begin_;  // cells + 1
  std::vector<std::uint32_t> by_cell_;   // particle indices sorted by cell (stable)
};

}  // namespace mpm
