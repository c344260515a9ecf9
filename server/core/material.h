// The closed set of constitutive models and their parameters (seed section 2.1).
//
// A Model holds a table of Materials; each particle stores an index into it. Per-object
// overrides are separate table entries, so the hot loop never looks anything up but the entry.
// Units: moduli in Pa (N/m^2), density in kg/m^3; the seed's scene uses rho = 1.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"

namespace mpm {

enum class MaterialType : std::uint8_t {
  kFluid = 0,    // weakly compressible fluid: Cauchy stress K (J - 1) I, J evolved directly.
  kElastic = 1,  // fixed corotated elasticity from E and nu.
  kSnow = 2,     // corotated with hardening exp(xi (1 - Jp)) and clamped singular values.
  kSand = 3,     // Hencky elasticity, Drucker-Prager plasticity (constitutive/sand.h).
  kPlasticine = 4,  // Hencky elasticity, von Mises plasticity (constitutive/plasticine.h).
  kNeoHookean = 5,  // compressible Neo-Hookean elasticity (constitutive/neo_hookean.h).
};

const char* MaterialTypeName(MaterialType type);

struct Material {
  std::string name;
  MaterialType type = MaterialType::kFluid;
  Real bulk_modulus = 400;     // K, fluid only (seed: 400).
  Real youngs_modulus = 5000;  // E, elastic and snow (seed: 5000).
  Real poisson_ratio = 0.2;    // nu in [0, 0.5), elastic and snow (seed: 0.2).
  Real hardening = 10;         // xi, snow only (seed: 10).
  Real theta_c = 2.5e-2;       // snow: singular values clamped below at 1 - theta_c (seed).
  Real theta_s = 4.5e-3;       // snow: singular values clamped above at 1 + theta_s (seed).
  Real viscosity = 0;          // mu, Pa s, fluid only: viscous stress 2 mu dev(D); 0 = inviscid.
  Real friction_angle_deg = 30;  // sand: internal friction angle, degrees in (0, 80].
  Real cohesion = 0;           // sand: shear strength at zero pressure, Pa.
  Real yield_stress = 100;     // plasticine: uniaxial von Mises yield stress, Pa.
  Real plastic_hardening = 0;  // plasticine: linear hardening modulus H, Pa.

  // Lame parameters from E and nu (seed section 2.1 (2)).
  Real Mu() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
  Real Lambda() const {
    return youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio));
  }
  // Drucker-Prager cone slope alpha = sqrt(2/3) 2 sin(phi) / (3 - sin(phi)) (Klar et al. 2016,
  // defined after Eq. 27: the cone through Mohr-Coulomb's compression meridian).
  Real SandAlpha() const;
  // Shift of the cone's tip along the log-strain trace axis, per axis: the tip lies at the
  // hydrostatic Kirchhoff stress c cot(phi) (Mohr-Coulomb's apex), i.e. at log strain
  // c cot(phi) / (3 K) on each axis, K = lambda + 2 mu / 3. 0 without cohesion.
  Real SandTipStrain() const;
  // Squared P-wave speed times density, (lambda + 2 mu) or K, in Pa, before hardening.
  Real WaveModulus() const {
    return type == MaterialType::kFluid ? bulk_modulus : Lambda() + 2 * Mu();
  }
};

// The seed's three materials with the seed's constants, named "fluid", "elastic", "snow".
Material SeedFluid();
Material SeedElastic();
Material SeedSnow();

// The materials every scene has by name, one per model with its defaults, named as the
// model (MaterialTypeName): the seed's three, then "sand", "plasticine", "neo_hookean".
std::vector<Material> BuiltinMaterials();

}  // namespace mpm
