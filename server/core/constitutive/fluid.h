// Weakly compressible fluid (seed section 2.1 (1)).
//
// The fluid keeps no deformation gradient: its volume ratio J is evolved directly in G2P as
// J <- (1 + dt tr C) J (seed 2.1 (1), last equation), which avoids the catastrophic growth of F
// and needs no SVD. The Cauchy stress sigma = K (J - 1) I takes the place of P(F) F^T.
#pragma once

#include "core/types.h"

namespace mpm::fluid {

// Returns the seed's stand-in for P(F) F^T: K (J - 1) I, in Pa. `j` is the volume ratio.
inline Mat3 KirchhoffStress(Real bulk_modulus, Real j) {
  return Mat3::Identity() * (bulk_modulus * (j - 1));
}

// Volume-ratio update from the APIC affine matrix C (1/s) over a step dt (s).
inline Real UpdateJ(Real j, const Mat3& c, Real dt) { return j * (1 + dt * c.trace()); }

}  // namespace mpm::fluid
