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
// (true for every particle inside the domain), so truncation is the floor; one axis at a time.
inline void StencilAxis(Real g, int* base, Real* f, Real* w0, Real* w1, Real* w2) {
  *base = static_cast<int>(g - Real(0.5));
  const Real fx = g - static_cast<Real>(*base);
  *f = fx;
  *w0 = Real(0.5) * (Real(1.5) - fx) * (Real(1.5) - fx);
  *w1 = Real(0.75) - (fx - 1) * (fx - 1);
  *w2 = Real(0.5) * (fx - Real(0.5)) * (fx - Real(0.5));
}

inline BSplineStencil QuadraticStencil(const Vec3& x_grid) {
  BSplineStencil s;
  for (int a = 0; a < 3; ++a)
    StencilAxis(x_grid(a), &s.base(a), &s.fx(a), &s.w[a][0], &s.w[a][1], &s.w[a][2]);
  return s;
}

// The stencils of N positions at once, structure of arrays: entry [..][b] belongs to
// position b. Computed across positions in vector lanes with QuadraticStencil's arithmetic.
template <int N>
struct StencilBatch {
  int base[3][N];
  Real fx[3][N];
  Real w[3][3][N];
  BSplineStencil operator[](int b) const {
    BSplineStencil s;
    for (int a = 0; a < 3; ++a) {
      s.base(a) = base[a][b];
      s.fx(a) = fx[a][b];
      for (int k = 0; k < 3; ++k) s.w[a][k] = w[a][k][b];
    }
    return s;
  }
};

// Fills *out from positions in grid units g[axis][b] (each >= 0.5, as for QuadraticStencil).
template <int N>
inline void QuadraticStencils(const Real (&g)[3][N], StencilBatch<N>* out) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < N; ++b)
      StencilAxis(g[a][b], &out->base[a][b], &out->fx[a][b], &out->w[a][0][b], &out->w[a][1][b],
                  &out->w[a][2][b]);
}

}  // namespace mpm
