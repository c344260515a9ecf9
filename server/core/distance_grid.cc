#include "core/distance_grid.h"

#include <cmath>

namespace mpm {

Real DistanceGrid::At(int i, int j, int k) const {
  constexpr int b = kBrick;
  const std::int32_t index =
      brick_index[(std::size_t(i / b) * bricks.y() + j / b) * bricks.z() + k / b];
  if (index == kOutside) return band;
  if (index == kInside) return -band;
  return values[std::size_t(index) + (i % b) * b * b + (j % b) * b + k % b];
}

Real DistanceGrid::Sample(const Vec3& p, Vec3* gradient) const {
  const Vec3 u = (p - origin) / h;
  const Vec3i n = points();
  int base[3];
  Real f[3];
  for (int a = 0; a < 3; ++a) {
    const Real fl = std::floor(u(a));
    // Outside the lattice (NaN included): nothing is in contact there.
    if (!(fl >= 0 && fl <= Real(n(a) - 2))) {
      gradient->setZero();
      return band;
    }
    base[a] = static_cast<int>(fl);
    f[a] = u(a) - fl;
  }
  Real c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = At(base[0] + a, base[1] + b, base[2] + d);
  // Trilinear interpolation along z, then y, then x; the gradient of the same interpolant.
  Real cz[2][2], dz[2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      cz[a][b] = c[a][b][0] + f[2] * (c[a][b][1] - c[a][b][0]);
      dz[a][b] = c[a][b][1] - c[a][b][0];
    }
  Real cy[2], dy[2], dzy[2];
  for (int a = 0; a < 2; ++a) {
    cy[a] = cz[a][0] + f[1] * (cz[a][1] - cz[a][0]);
    dy[a] = cz[a][1] - cz[a][0];
    dzy[a] = dz[a][0] + f[1] * (dz[a][1] - dz[a][0]);
  }
  const Real inv_h = 1 / h;
  (*gradient)(0) = (cy[1] - cy[0]) * inv_h;
  (*gradient)(1) = (dy[0] + f[0] * (dy[1] - dy[0])) * inv_h;
  (*gradient)(2) = (dzy[0] + f[0] * (dzy[1] - dzy[0])) * inv_h;
  return cy[0] + f[0] * (cy[1] - cy[0]);
}

}  // namespace mpm
