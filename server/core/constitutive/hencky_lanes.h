// Hencky strain elasticity (hencky.h) of up to N particles at once, across vector lanes: the
// pieces the sand and plasticine return mappings share (sand_lanes.h, plasticine_lanes.h).
// Structure of arrays as corotated_lanes.h: sigma[a][b] is singular value a of particle b,
// Mat3Lanes entry [r][c][b] element (r, c) of its matrix. Each lane does the arithmetic of the
// one-particle function, with log and exp of core/lane_math.h (1 ulp from std::log, std::exp);
// a lane's result never depends on the other lanes. Loops run over all N lanes.
#pragma once

#include <cmath>

#include "core/constitutive/corotated_lanes.h"
#include "core/constitutive/hencky.h"
#include "core/lane_math.h"
#include "core/types.h"

namespace mpm::hencky {

template <int N>
using Mat3Lanes = corotated::Mat3Lanes<N>;

// Principal Hencky strains log(max(sigma, kMinStretch)) (Strain); clamped[b] = 1 where some
// sigma of lane b is below kMinStretch.
template <int N>
inline void StrainLanes(const Real (&sigma)[3][N], Real (&eps)[3][N], int (&clamped)[N]) {
  for (int b = 0; b < N; ++b) {
    int below = 0;
    for (int a = 0; a < 3; ++a) {
      const Real s = sigma[a][b];
      below |= s < kMinStretch;
      eps[a][b] = lanes::Log(s < kMinStretch ? kMinStretch : s);
    }
    clamped[b] = below;
  }
}

// The trace of a principal strain e, its deviatoric part e_hat = e - tr(e) / 3 and |e_hat|
// (one lane; the split both return mappings project with).
inline Real Deviator(const Real (&e)[3], Real* trace, Real (&e_hat)[3]) {
  *trace = (e[0] + e[1]) + e[2];
  for (int a = 0; a < 3; ++a) e_hat[a] = e[a] - *trace / 3;
  return std::sqrt((e_hat[0] * e_hat[0] + e_hat[1] * e_hat[1]) + e_hat[2] * e_hat[2]);
}

// f = U diag(exp(eps)) V^T in lanes where update[b] (DeformationFromStrain); others keep f.
template <int N>
inline void DeformationsFromStrains(const Mat3Lanes<N>& u, const Real (&eps)[3][N], const Mat3Lanes<N>& v,
                                    const int (&update)[N], Mat3Lanes<N>* f) {
  for (int b = 0; b < N; ++b) {
    const Real s[3] = {lanes::Exp(eps[0][b]), lanes::Exp(eps[1][b]), lanes::Exp(eps[2][b])};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const Real rebuilt = (u.e[r][0][b] * s[0]) * v.e[c][0][b] + (u.e[r][1][b] * s[1]) * v.e[c][1][b] +
                             (u.e[r][2][b] * s[2]) * v.e[c][2][b];
        f->e[r][c][b] = update[b] ? rebuilt : f->e[r][c][b];
      }
  }
}

// tau = U diag(2 mu eps + lambda tr(eps) 1) U^T, Pa (PrincipalStress, KirchhoffStress).
template <int N>
inline void KirchhoffStresses(const Mat3Lanes<N>& u, const Real (&eps)[3][N], const Real (&mu)[N],
                              const Real (&lambda)[N], Mat3Lanes<N>* tau) {
  for (int b = 0; b < N; ++b) {
    const Real volumetric = lambda[b] * ((eps[0][b] + eps[1][b]) + eps[2][b]);
    const Real t[3] = {2 * mu[b] * eps[0][b] + volumetric, 2 * mu[b] * eps[1][b] + volumetric,
                       2 * mu[b] * eps[2][b] + volumetric};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        tau->e[r][c][b] = (u.e[r][0][b] * t[0]) * u.e[c][0][b] + (u.e[r][1][b] * t[1]) * u.e[c][1][b] +
                          (u.e[r][2][b] * t[2]) * u.e[c][2][b];
  }
}

}  // namespace mpm::hencky
