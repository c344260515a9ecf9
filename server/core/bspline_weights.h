// Quadratic B-spline weights on the 3x3x3 stencil (seed section 2.1; Jiang et al. 2016,
// "The affine particle-in-cell method", eq. 8 with the quadratic kernel).
//
// For a particle at x (m) on a grid of spacing dx, the stencil's first node is
// base = floor(x / dx - 0.5) and fx = x / dx - base lies in [0.5, 1.5). Along each axis
//   w0 = 0.5 (1.5 - fx)^2,  w1 = 0.75 - (fx - 1)^2,  w2 = 0.5 (fx - 0.5)^2,
// for nodes base, base + 1, base + 2. The weights sum to 1 and have zero first moment:
// sum_i w_i (i - fx) = 0.
#pragma once

#include "core/types.h"

namespace mpm {

struct BSplineStencil {
  Vec3i base;    // index of the first stencil node per axis
  Vec3 fx;       // x / dx - base, in [0.5, 1.5) per axis
  Real w[3][3];  // w[axis][k] for node base + k
};

// Computes the stencil of a position given in grid units (x / dx), x / dx >= 0.5 per axis
// (true for every particle inside the domain), so truncation is the floor.
inline BSplineStencil QuadraticStencil(const Vec3& x_grid) {
  BSplineStencil s;
  for (int a = 0; a < 3; ++a) {
    s.base(a) = static_cast<int>(x_grid(a) - Real(0.5));
    const Real b = static_cast<Real>(s.base(a));
    const Real f = x_grid(a) - b;
    s.fx(a) = f;
    s.w[a][0] = Real(0.5) * (Real(1.5) - f) * (Real(1.5) - f);
    s.w[a][1] = Real(0.75) - (f - 1) * (f - 1);
    s.w[a][2] = Real(0.5) * (f - Real(0.5)) * (f - Real(0.5));
  }
  return s;
}

}  // namespace mpm
