// Plasticine's return mapping (plasticine.h: von Mises radial return on the Hencky strain with
// linear hardening) of up to N particles at once, across vector lanes (hencky_lanes.h), each
// lane the arithmetic of plasticine::ReturnMapping.
#pragma once

#include <cmath>

#include "core/constitutive/hencky_lanes.h"
#include "core/constitutive/plasticine.h"

namespace mpm::plasticine {

// plasticine::Yield per lane.
template <int N>
struct YieldLanes {
  Real mu[N], lambda[N], stress[N], hardening[N];
  void Set(int b, const Yield& y) { mu[b] = y.mu, lambda[b] = y.lambda, stress[b] = y.stress, hardening[b] = y.hardening; }
};

// Given the trial F = U diag(sigma) V^T of each lane (in *f): updates *f and jp (1 + the
// accumulated plastic strain) and sets tau, Pa, as plasticine::ReturnMapping.
template <int N>
inline void ReturnMappings(const YieldLanes<N>& y, const hencky::Mat3Lanes<N>& u, const Real (&sigma)[3][N],
                           const hencky::Mat3Lanes<N>& v, hencky::Mat3Lanes<N>* f, Real (&jp)[N],
                           hencky::Mat3Lanes<N>* tau) {
  const Real sqrt_two_thirds = std::sqrt(Real(2) / 3);
  Real eps[3][N];
  int clamped[N], update[N];
  hencky::StrainLanes(sigma, eps, clamped);
  for (int b = 0; b < N; ++b) {
    const Real a = jp[b] - 1;
    const Real e[3] = {eps[0][b], eps[1][b], eps[2][b]};
    Real trace, e_hat[3];
    const Real norm = hencky::Deviator(e, &trace, e_hat);
    const Real excess = 2 * y.mu[b] * norm - sqrt_two_thirds * (y.stress[b] + y.hardening[b] * a);
    const bool yielded = excess > 0;
    const Real delta_gamma = excess / (2 * y.mu[b] + Real(2) / 3 * y.hardening[b]);
    const Real scale = delta_gamma / norm;  // used where it yielded only
    for (int c = 0; c < 3; ++c) {
      const Real returned = eps[c][b] - scale * e_hat[c];
      eps[c][b] = yielded ? returned : eps[c][b];
    }
    const Real grown = a + sqrt_two_thirds * delta_gamma;
    update[b] = yielded || clamped[b];
    jp[b] = update[b] ? 1 + (yielded ? grown : a) : jp[b];
  }
  hencky::DeformationsFromStrains(u, eps, v, update, f);
  hencky::KirchhoffStresses(u, eps, y.mu, y.lambda, tau);
}

}  // namespace mpm::plasticine
