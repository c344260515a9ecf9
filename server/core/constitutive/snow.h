// Snow: corotated elasticity with hardening and plasticity (seed section 2.1 (3), after
// Stomakhin et al. 2013, "A material point method for snow simulation").
//
// Lame parameters scale by h = exp(xi (1 - Jp)); the singular values of F are clamped to
// [1 - theta_c, 1 + theta_s] and what the clamp removes moves into the plastic volume ratio:
// Jp <- Jp * prod(sigma_old / sigma_new). F is rebuilt as U diag(sigma_new) V^T.
#pragma once

#include <cmath>
#include <limits>

#include "core/types.h"

namespace mpm::snow {

// Hardening factor h = exp(xi (1 - Jp)) (dimensionless).
inline Real Hardening(Real xi, Real jp) { return std::exp(xi * (1 - jp)); }

// True when the symmetric 3x3 matrix a is positive definite (Sylvester's criterion: its
// leading principal minors are positive).
inline bool PositiveDefinite(const Mat3& a) {
  return a(0, 0) > 0 && a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0) > 0 && a.determinant() > 0;
}

// True when det f > 0 and every singular value of f lies inside [1 - theta_c, 1 + theta_s], so
// the clamp below would change nothing: the eigenvalues of f^T f (the squared singular values)
// lie inside the squared band exactly when f^T f - lo I and hi I - f^T f are positive definite.
// The band is narrowed by a few ulps of f^T f, so rounding never makes values just outside
// count as inside; false for a reflection, whose smallest signed singular value is negative.
inline bool InsideElasticBand(const Mat3& f, Real theta_c, Real theta_s) {
  if (!(f.determinant() > 0)) return false;
  const Mat3 c = f.transpose() * f;
  constexpr Real kMargin = 16 * std::numeric_limits<Real>::epsilon();
  const Real lo = (1 - theta_c) * (1 - theta_c) + kMargin;
  const Real hi = (1 + theta_s) * (1 + theta_s) - kMargin;
  return PositiveDefinite(c - lo * Mat3::Identity()) && PositiveDefinite(hi * Mat3::Identity() - c);
}

// Clamps `sigma` in place to [1 - theta_c, 1 + theta_s] and returns the updated Jp.
inline Real ProjectPlasticity(Vec3* sigma, Real jp, Real theta_c, Real theta_s) {
  for (int d = 0; d < 3; ++d) {
    const Real old_sigma = (*sigma)(d);
    const Real new_sigma = std::fmin(std::fmax(old_sigma, 1 - theta_c), 1 + theta_s);
    jp *= old_sigma / new_sigma;
    (*sigma)(d) = new_sigma;
  }
  return jp;
}

}  // namespace mpm::snow
