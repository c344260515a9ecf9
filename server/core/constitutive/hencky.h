// Hencky (logarithmic) strain elasticity in principal axes: the elastic part of sand and
// plasticine (the St. Venant-Kirchhoff model with Hencky strain of Klar et al. 2016).
//
// F = U diag(sigma) V^T, eps = log(sigma) (principal Hencky strain, dimensionless). The energy
// psi = mu |eps|^2 + lambda / 2 tr(eps)^2 gives the Kirchhoff stress
// tau = P F^T = U diag(2 mu eps + lambda tr(eps) 1) U^T, in Pa.
#pragma once

#include <cmath>

#include "core/types.h"

namespace mpm::hencky {

// Smallest singular value taken for the log: a particle compressed further (or inverted,
// where the rotation-variant SVD gives a negative sigma) is treated as stretched by this.
inline constexpr Real kMinStretch = Real(0.05);

// Principal Hencky strain log(max(sigma, kMinStretch)).
inline Vec3 Strain(const Vec3& sigma) {
  return sigma.cwiseMax(kMinStretch).array().log().matrix();
}

// Principal Kirchhoff stresses 2 mu eps + lambda tr(eps), Pa.
inline Vec3 PrincipalStress(const Vec3& eps, Real mu, Real lambda) {
  return (2 * mu) * eps + Vec3::Constant(lambda * eps.sum());
}

// tau = U diag(tau_principal) U^T, Pa.
inline Mat3 KirchhoffStress(const Mat3& u, const Vec3& tau_principal) {
  return u * tau_principal.asDiagonal() * u.transpose();
}

// F = U diag(exp(eps)) V^T.
inline Mat3 DeformationFromStrain(const Mat3& u, const Vec3& eps, const Mat3& v) {
  return u * eps.array().exp().matrix().asDiagonal() * v.transpose();
}

}  // namespace mpm::hencky
