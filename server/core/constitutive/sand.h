// Sand: Hencky elasticity with Drucker-Prager plasticity, the return mapping in log-strain
// space of Klar et al. 2016 ("Drucker-Prager elastoplasticity for sand animation", Sec. 7.3,
// Eq. 27), with the volume correction of Tampubolon et al. 2017 ("Multi-species
// simulation of porous sand and water mixtures", Sec. 4.3.1).
//
// Yield condition on the Kirchhoff stress tau: |dev tau| + alpha tr(tau) <= 0 (Klar Sec. 7.3),
// alpha = sqrt(2/3) 2 sin(phi) / (3 - sin(phi)). In strain (tau = 2 mu eps + lambda tr eps 1),
// with eps_hat = dev eps:
//   case II, tr eps >= 0 (expansion): no stress is held, eps <- 0 (the cone's tip);
//   else delta_gamma = |eps_hat| + (3 lambda + 2 mu) / (2 mu) alpha tr(eps) (Klar Eq. 27);
//   case I, delta_gamma <= 0: inside the cone, eps stays;
//   case III: eps <- eps - delta_gamma eps_hat / |eps_hat| (onto the cone, along dev).
// Cohesion c moves the tip to the hydrostatic stress c cot(phi): the projection runs on
// eps - eps_c 1 (Material::SandTipStrain), which adds back afterwards.
// Volume correction: the plastic volume ratio Jp (Particles::jp) records the volume that
// projection removed, log Jp += log det F_trial - log det F_new, and the next trial strain is
// eps + log(Jp) / 3, so sand compressed after being pulled apart first regains its density
// without stress instead of pushing back from an inflated rest state.
#pragma once

#include <cmath>

#include "core/constitutive/hencky.h"
#include "core/types.h"

namespace mpm::sand {

struct Cone {
  Real mu = 0, lambda = 0;  // Lame parameters, Pa
  Real alpha = 0;           // cone slope (Material::SandAlpha)
  Real tip = 0;             // log strain of the tip per axis (Material::SandTipStrain)
};

enum class Case { kInside, kTip, kShear };  // Klar's cases I, II, III

// Projects the principal log strain `eps` onto the Drucker-Prager cone; returns which case.
inline Case Project(const Cone& cone, Vec3* eps) {
  const Vec3 e = *eps - Vec3::Constant(cone.tip);
  const Real trace = e.sum();
  if (trace >= 0) {  // case II: expansion, to the tip
    *eps = Vec3::Constant(cone.tip);
    return Case::kTip;
  }
  const Vec3 e_hat = e - Vec3::Constant(trace / 3);
  const Real e_hat_norm = e_hat.norm();
  const Real delta_gamma =
      e_hat_norm + (3 * cone.lambda + 2 * cone.mu) / (2 * cone.mu) * cone.alpha * trace;
  if (delta_gamma <= 0 || e_hat_norm <= 0) return Case::kInside;  // case I
  *eps = e - (delta_gamma / e_hat_norm) * e_hat + Vec3::Constant(cone.tip);  // case III
  return Case::kShear;
}

// One substep's plasticity of a sand particle given the trial F = U diag(sigma) V^T: updates
// *f and the plastic volume ratio *jp, and returns the Kirchhoff stress tau in Pa.
// log Jp grows by tr(eps_trial) - tr(eps_new): cases I and III keep the corrected trace, so
// they give all of log Jp back (Jp = 1); only the tip takes volume away.
inline Mat3 ReturnMapping(const Cone& cone, const Mat3& u, const Vec3& sigma, const Mat3& v,
                          Mat3* f, Real* jp) {
  const Vec3 eps_trial = hencky::Strain(sigma);
  Vec3 eps = eps_trial;
  const bool corrected = *jp != 1;
  if (corrected) eps += Vec3::Constant(std::log(*jp) / 3);  // Tampubolon Sec. 4.3.1
  const Case c = Project(cone, &eps);
  const bool clamped = (sigma.array() < hencky::kMinStretch).any();
  if (c == Case::kTip) {
    *jp *= std::exp(eps_trial.sum() - 3 * cone.tip);
    *f = cone.tip == 0 ? Mat3(u * v.transpose()) : hencky::DeformationFromStrain(u, eps, v);
    return hencky::KirchhoffStress(u, hencky::PrincipalStress(eps, cone.mu, cone.lambda));
  }
  *jp = 1;
  if (c == Case::kShear || corrected || clamped) *f = hencky::DeformationFromStrain(u, eps, v);
  return hencky::KirchhoffStress(u, hencky::PrincipalStress(eps, cone.mu, cone.lambda));
}

}  // namespace mpm::sand
