// Compressible Neo-Hookean elasticity (rubber, jelly; Bonet & Wood 2008, "Nonlinear Continuum
// Mechanics for Finite Element Analysis", Sec. 6.4.3, Eqs. 6.27-6.29).
//
// psi(F) = mu / 2 (tr(F^T F) - 3) - mu ln J + lambda / 2 (ln J)^2, J = det F, so
// P = mu (F - F^-T) + lambda ln J F^-T and the Kirchhoff stress needs no inverse:
// tau = P F^T = mu (F F^T - I) + lambda ln J I   (Pa).
// As J -> 0 (or J <= 0, an inverted particle) ln J has no value: below J0 = 0.1 the
// volumetric stress continues along its tangent, lambda (ln J0 + (J - J0) / J0), so it stays
// finite, keeps growing with compression, and pushes an inverted particle back out.
#pragma once

#include <cmath>

#include <Eigen/LU>

#include "core/types.h"

namespace mpm::neo_hookean {

inline constexpr Real kTangentJ = Real(0.1);

// ln J, continued below kTangentJ by its tangent there.
inline Real LogJ(Real j) {
  if (j >= kTangentJ) return std::log(j);
  return std::log(kTangentJ) + (j - kTangentJ) / kTangentJ;
}

// Strain energy density psi(F), J/m^3 (Pa); only for det F > 0.
inline Real Energy(const Mat3& f, Real mu, Real lambda) {
  const Real log_j = std::log(f.determinant());
  return mu / 2 * (f.squaredNorm() - 3) - mu * log_j + lambda / 2 * log_j * log_j;
}

// First Piola-Kirchhoff stress P(F), Pa; only for det F > 0.
inline Mat3 PiolaStress(const Mat3& f, Real mu, Real lambda) {
  const Mat3 f_inv_t = f.inverse().transpose();
  return mu * (f - f_inv_t) + lambda * std::log(f.determinant()) * f_inv_t;
}

// Kirchhoff stress tau = P F^T, Pa, defined for every F.
inline Mat3 KirchhoffStress(const Mat3& f, Real mu, Real lambda) {
  Mat3 tau = mu * (f * f.transpose());
  tau.diagonal().array() += lambda * LogJ(f.determinant()) - mu;
  return tau;
}

}  // namespace mpm::neo_hookean
