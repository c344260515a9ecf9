// Snow: corotated elasticity with hardening and plasticity (seed section 2.1 (3), after
// Stomakhin et al. 2013, "A material point method for snow simulation").
//
// Lame parameters scale by h = exp(xi (1 - Jp)); the singular values of F are clamped to
// [1 - theta_c, 1 + theta_s] and what the clamp removes moves into the plastic volume ratio:
// Jp <- Jp * prod(sigma_old / sigma_new). F is rebuilt as U diag(sigma_new) V^T.
#pragma once

#include <cmath>

#include "core/types.h"

namespace mpm::snow {

// Hardening factor h = exp(xi (1 - Jp)) (dimensionless).
inline Real Hardening(Real xi, Real jp) { return std::exp(xi * (1 - jp)); }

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
