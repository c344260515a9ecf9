// Weakly compressible fluid (seed section 2.1 (1)).
//
// The fluid keeps no deformation gradient: its volume ratio J is evolved directly in G2P as
// J <- (1 + dt tr C) J (seed 2.1 (1), last equation), which avoids the catastrophic growth of F
// and needs no SVD. The Cauchy stress sigma = K (J - 1) I takes the place of P(F) F^T.
// A viscous fluid adds the Newtonian stress 2 mu dev(D), D = sym(C) the rate of deformation
// (C approximates the velocity gradient in APIC), as the Kirchhoff stress J 2 mu dev(D).
#pragma once

#include "core/types.h"

namespace mpm::fluid {

// Returns the seed's stand-in for P(F) F^T: K (J - 1) I, in Pa. `j` is the volume ratio.
// The diagonal entry of the Kirchhoff stress below, K (J - 1), Pa.
inline Real KirchhoffPressure(Real bulk_modulus, Real j) { return bulk_modulus * (j - 1); }

inline Mat3 KirchhoffStress(Real bulk_modulus, Real j) {
  return Mat3::Identity() * KirchhoffPressure(bulk_modulus, j);
}

// Newtonian viscous Kirchhoff stress J 2 mu dev(sym C), Pa, for the dynamic viscosity mu
// (Pa s) and the APIC affine matrix C (1/s).
inline Mat3 ViscousStress(Real viscosity, const Mat3& c, Real j) {
  Mat3 d = Real(0.5) * (c + c.transpose());
  d.diagonal().array() -= d.trace() / 3;
  return (2 * viscosity * j) * d;
}

// Volume-ratio update from the APIC affine matrix C (1/s) over a step dt (s).
inline Real UpdateJ(Real j, const Mat3& c, Real dt) { return j * (1 + dt * c.trace()); }

}  // namespace mpm::fluid
