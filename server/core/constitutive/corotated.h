// Fixed corotated elasticity (seed section 2.1, the Corotated model).
//
// P(F) = 2 mu (F - U V^T) + lambda (J - 1) J F^-T, hence
// P(F) F^T = 2 mu (F - R) F^T + lambda (J - 1) J I with R = U V^T and J = det F, which needs no
// inverse. U, V, sigma come from the rotation-variant SVD (core/svd3.h).
#pragma once

#include "core/types.h"

namespace mpm::corotated {

// Returns P(F) F^T in Pa given the rotation R = U V^T of F, J = det F and the Lame parameters
// mu, lambda (Pa).
inline Mat3 KirchhoffStressFromRotation(const Mat3& f, const Mat3& r, Real j, Real mu,
                                        Real lambda) {
  Mat3 tau = (2 * mu) * (f - r) * f.transpose();
  tau.diagonal().array() += lambda * (j - 1) * j;
  return tau;
}

// Returns P(F) F^T in Pa given F = U diag(sigma) V^T and the Lame parameters mu, lambda (Pa).
inline Mat3 KirchhoffStress(const Mat3& f, const Mat3& u, const Vec3& sigma, const Mat3& v,
                            Real mu, Real lambda) {
  return KirchhoffStressFromRotation(f, u * v.transpose(), sigma.prod(), mu, lambda);
}

}  // namespace mpm::corotated
