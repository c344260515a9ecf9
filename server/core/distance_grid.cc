#include "core/distance_grid.h"

#include <algorithm>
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

bool DistanceGrid::AllOutside(const Eigen::AlignedBox<Real, 3>& box) const {
  const Vec3i n = points();
  Vec3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    // Lattice points [floor, floor + 1] around each coordinate of the box.
    const Real l = std::floor((box.min()(a) - origin(a)) / h);
    const Real u = std::floor((box.max()(a) - origin(a)) / h) + 1;
    if (!(u >= 0 && l <= Real(n(a) - 1))) return true;  // off the lattice on this axis
    lo(a) = static_cast<int>(std::max(l, Real(0))) / kBrick;
    hi(a) = static_cast<int>(std::min(u, Real(n(a) - 1))) / kBrick;
  }
  for (int i = lo(0); i <= hi(0); ++i)
    for (int j = lo(1); j <= hi(1); ++j)
      for (int k = lo(2); k <= hi(2); ++k)
        if (brick_index[(std::size_t(i) * bricks.y() + j) * bricks.z() + k] != kOutside) return false;
  return true;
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
      if (gradient) gradient->setZero();
      return band;
    }
    base[a] = static_cast<int>(fl);
    f[a] = u(a) - fl;
  }
  Real c[2][2][2];
  constexpr int kb = kBrick;
  if (base[0] % kb < kb - 1 && base[1] % kb < kb - 1 && base[2] % kb < kb - 1) {
    // All 8 corners in one brick (7 cells in 8 along each axis): one brick lookup.
    const std::int32_t index =
        brick_index[(std::size_t(base[0] / kb) * bricks.y() + base[1] / kb) * bricks.z() +
                    base[2] / kb];
    if (index < 0) {
      if (gradient) gradient->setZero();
      return index == kOutside ? band : -band;
    }
    const float* v = values.data() + index + (base[0] % kb) * kb * kb + (base[1] % kb) * kb +
                     base[2] % kb;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) c[a][b][d] = v[a * kb * kb + b * kb + d];
  } else {
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) c[a][b][d] = At(base[0] + a, base[1] + b, base[2] + d);
  }
  // Trilinear interpolation along z, then y, then x; the gradient of the same interpolant.
  if (!gradient) {
    Real cz[2][2];
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) cz[a][b] = c[a][b][0] + f[2] * (c[a][b][1] - c[a][b][0]);
    const Real cy0 = cz[0][0] + f[1] * (cz[0][1] - cz[0][0]);
    const Real cy1 = cz[1][0] + f[1] * (cz[1][1] - cz[1][0]);
    return cy0 + f[0] * (cy1 - cy0);
  }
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
