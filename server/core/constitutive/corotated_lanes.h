// Fixed corotated elasticity (corotated.h) of up to N particles at once, across vector lanes:
// structure of arrays, entry [r][c][b] of a Mat3Lanes is element (r, c) of particle b's matrix.
// Each lane does the arithmetic of the one-particle functions (PolarRotation in polar3.h,
// KirchhoffStressFromRotation); a lane's result never depends on the other lanes (a lane that
// has converged keeps its value while the others iterate), so it does not depend on which
// particles share a batch. Loops run over all N lanes; inactive ones compute and are ignored.
#pragma once

#include <limits>

#include "core/types.h"

namespace mpm::corotated {

template <int N>
struct Mat3Lanes {
  Real e[3][3][N];
};

// Trial deformation gradients F_new = (I + dt C) F per lane (seed 2.1, eq. 2).
template <int N>
inline void TrialF(Real dt, const Mat3Lanes<N>& c, const Mat3Lanes<N>& f, Mat3Lanes<N>* out) {
  for (int b = 0; b < N; ++b)
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) {
        Real sum = f.e[r][col][b];
        for (int k = 0; k < 3; ++k) sum += dt * c.e[r][k][b] * f.e[k][col][b];
        out->e[r][col][b] = sum;
      }
}

// Polar rotations R of the lanes of f (Newton's iteration X <- (X + X^-T) / 2, as
// PolarRotation): ok[b] = 1 where it converged within max_iterations with det X safely
// positive throughout, else 0 (r unspecified there: the caller falls back to an SVD).
template <int N>
inline void PolarRotations(const Mat3Lanes<N>& f, Mat3Lanes<N>* r, int (&ok)[N],
                           int max_iterations = 12) {
  constexpr Real kTol = 16 * std::numeric_limits<Real>::epsilon();
  Mat3Lanes<N>& x = *r;
  x = f;
  int running[N];
  for (int b = 0; b < N; ++b) {
    running[b] = 1;
    ok[b] = 0;
  }
  for (int it = 0; it < max_iterations; ++it) {
    int any = 0;
    for (int b = 0; b < N; ++b) {
      Real m[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m[i][j] = x.e[i][j][b];
      Real cof[3][3];
      cof[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
      cof[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
      cof[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
      cof[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
      cof[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
      cof[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
      cof[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
      cof[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
      cof[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
      const Real det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
      Real squared = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) squared += m[i][j] * m[i][j];
      // Relative to the scale of x: nearly singular or inverted matrices go to the SVD.
      // PolarRotation's det > 1e-3 |x|^3, squared (a square root would keep the loop from
      // vectorising: it may set errno).
      const int good = (det > 0) & (det * det > Real(1e-6) * (squared * squared * squared));
      const Real inv = Real(1) / det;
      Real change = 0;
      Real next[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          next[i][j] = Real(0.5) * (m[i][j] + cof[i][j] * inv);
          change += (next[i][j] - m[i][j]) * (next[i][j] - m[i][j]);
        }
      const int step = running[b] & good;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) x.e[i][j][b] = step ? next[i][j] : m[i][j];
      const int converged = step & (change <= kTol * kTol * Real(3));
      ok[b] |= converged;
      running[b] = step & !converged;
      any |= running[b];
    }
    if (!any) break;
  }
}

// P(F) F^T = 2 mu (F - R) F^T + lambda (J - 1) J I per lane, J = det F (Pa).
template <int N>
inline void KirchhoffStressesFromRotations(const Mat3Lanes<N>& f, const Mat3Lanes<N>& r,
                                           const Real (&mu)[N], const Real (&lambda)[N],
                                           Mat3Lanes<N>* tau) {
  for (int b = 0; b < N; ++b) {
    Real m[3][3], d[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        m[i][j] = f.e[i][j][b];
        d[i][j] = m[i][j] - r.e[i][j][b];
      }
    const Real j = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                   m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                   m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    const Real volume_term = lambda[b] * (j - 1) * j;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) {
        Real sum = 0;
        for (int k = 0; k < 3; ++k) sum += d[row][k] * m[col][k];
        tau->e[row][col][b] = 2 * mu[b] * sum + (row == col ? volume_term : Real(0));
      }
  }
}

}  // namespace mpm::corotated
