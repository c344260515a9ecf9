// Plasticine (clay, metal): Hencky elasticity with von Mises plasticity and linear isotropic
// hardening, the radial return of Simo & Hughes 1998 ("Computational Inelasticity", Sec. 3.3.1,
// Box 3.2) applied to the principal log strain, where it is exact for isotropic elasticity
// (Simo 1992, "Algorithms for static and dynamic multiplicative plasticity", Sec. 3).
//
// Yield condition on the Kirchhoff stress: |dev tau| <= sqrt(2/3) (sigma_y + H a), a the
// accumulated equivalent plastic strain. With dev tau = 2 mu eps_hat the trial excess is
// f = 2 mu |eps_hat| - sqrt(2/3) (sigma_y + H a); f > 0 yields and
//   delta_gamma = f / (2 mu + 2 H / 3),  eps_hat <- eps_hat - delta_gamma eps_hat / |eps_hat|,
//   a <- a + sqrt(2/3) delta_gamma   (Box 3.2, steps 3-4),
// which lands on the grown yield surface exactly. The flow is isochoric: tr eps never changes.
// Particles::jp stores 1 + a (it starts at 1).
#pragma once

#include <cmath>

#include "core/constitutive/hencky.h"
#include "core/types.h"

namespace mpm::plasticine {

struct Yield {
  Real mu = 0, lambda = 0;  // Lame parameters, Pa
  Real stress = 0;          // uniaxial yield stress sigma_y, Pa
  Real hardening = 0;       // H, Pa
};

// Returns the von Mises radius |dev tau| allowed at accumulated plastic strain a, Pa.
inline Real Radius(const Yield& y, Real a) {
  return std::sqrt(Real(2) / 3) * (y.stress + y.hardening * a);
}

// Projects the principal log strain `eps` onto the von Mises cylinder at plastic strain *a,
// growing *a; returns true when it yielded.
inline bool Project(const Yield& y, Vec3* eps, Real* a) {
  const Real trace = eps->sum();
  const Vec3 e_hat = *eps - Vec3::Constant(trace / 3);
  const Real e_hat_norm = e_hat.norm();
  const Real excess = 2 * y.mu * e_hat_norm - Radius(y, *a);
  if (excess <= 0) return false;
  const Real delta_gamma = excess / (2 * y.mu + Real(2) / 3 * y.hardening);
  *eps -= (delta_gamma / e_hat_norm) * e_hat;
  *a += std::sqrt(Real(2) / 3) * delta_gamma;
  return true;
}

// One substep's plasticity of a plasticine particle given the trial F = U diag(sigma) V^T:
// updates *f and *jp (1 + a), and returns the Kirchhoff stress tau in Pa.
inline Mat3 ReturnMapping(const Yield& y, const Mat3& u, const Vec3& sigma, const Mat3& v,
                          Mat3* f, Real* jp) {
  Vec3 eps = hencky::Strain(sigma);
  Real a = *jp - 1;
  if (Project(y, &eps, &a) || (sigma.array() < hencky::kMinStretch).any()) {
    *jp = 1 + a;
    *f = hencky::DeformationFromStrain(u, eps, v);
  }
  return hencky::KirchhoffStress(u, hencky::PrincipalStress(eps, y.mu, y.lambda));
}

}  // namespace mpm::plasticine
