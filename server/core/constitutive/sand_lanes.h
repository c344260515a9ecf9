// Sand's return mapping (sand.h: Drucker-Prager on the Hencky strain with the volume
// correction) of up to N particles at once, across vector lanes (hencky_lanes.h): Klar's three
// cases as selects, each lane the arithmetic of sand::ReturnMapping.
#pragma once

#include "core/constitutive/hencky_lanes.h"
#include "core/constitutive/sand.h"

namespace mpm::sand {

// sand::Cone per lane.
template <int N>
struct ConeLanes {
  Real mu[N], lambda[N], alpha[N], tip[N];
  void Set(int b, const Cone& c) { mu[b] = c.mu, lambda[b] = c.lambda, alpha[b] = c.alpha, tip[b] = c.tip; }
};

// Given the trial F = U diag(sigma) V^T of each lane (in *f): updates *f and jp (> 0 in every
// lane: 1 in lanes without a sand particle) and sets tau, Pa, as sand::ReturnMapping.
template <int N>
inline void ReturnMappings(const ConeLanes<N>& k, const hencky::Mat3Lanes<N>& u, const Real (&sigma)[3][N],
                           const hencky::Mat3Lanes<N>& v, hencky::Mat3Lanes<N>* f, Real (&jp)[N],
                           hencky::Mat3Lanes<N>* tau) {
  Real eps_trial[3][N], eps[3][N];
  int clamped[N], update[N];
  hencky::StrainLanes(sigma, eps_trial, clamped);
  for (int b = 0; b < N; ++b) {
    const bool corrected = jp[b] != 1;
    const Real log_jp = lanes::Log(jp[b]);
    Real e[3];
    for (int a = 0; a < 3; ++a) {
      // The Tampubolon correction (adds exactly 0 where jp = 1), then Project's shift.
      const Real corrected_eps = corrected ? eps_trial[a][b] + log_jp / 3 : eps_trial[a][b];
      eps[a][b] = corrected_eps;
      e[a] = corrected_eps - k.tip[b];
    }
    Real trace, e_hat[3];
    const Real norm = hencky::Deviator(e, &trace, e_hat);
    const bool tip = trace >= 0;  // case II
    const Real delta_gamma = norm + (3 * k.lambda[b] + 2 * k.mu[b]) / (2 * k.mu[b]) * k.alpha[b] * trace;
    const bool shear = !tip && !(delta_gamma <= 0 || norm <= 0);  // case III (else I)
    const Real scale = delta_gamma / norm;                        // used in case III only
    for (int a = 0; a < 3; ++a) {
      const Real onto_cone = (e[a] - scale * e_hat[a]) + k.tip[b];
      eps[a][b] = tip ? k.tip[b] : shear ? onto_cone : eps[a][b];
    }
    // Only the tip takes volume away (log Jp grows by what projection removed).
    const Real removed = lanes::Exp(((eps_trial[0][b] + eps_trial[1][b]) + eps_trial[2][b]) - 3 * k.tip[b]);
    jp[b] = tip ? jp[b] * removed : Real(1);
    update[b] = tip || shear || corrected || clamped[b];
  }
  hencky::DeformationsFromStrains(u, eps, v, update, f);
  hencky::KirchhoffStresses(u, eps, k.mu, k.lambda, tau);
}

}  // namespace mpm::sand
