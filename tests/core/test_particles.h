// Helpers for the core tests: particles on a lattice in a box or a ball.
#pragma once

#include <cstdint>

#include "core/model.h"
#include "core/particles.h"

namespace mpm::testing {

// Appends particles at the centres of a lattice of spacing h inside [lo, hi], at rest,
// each of volume h^3 and mass rho h^3.
inline void AddLatticeBox(const Vec3& lo, const Vec3& hi, Real h, std::uint16_t material,
                          Particles* ps, Real rho = 1, std::uint16_t object = 0) {
  const Vec3 size = hi - lo;
  const Vec3i n((size / h).array().floor().cast<int>());
  for (int i = 0; i < n(0); ++i)
    for (int j = 0; j < n(1); ++j)
      for (int k = 0; k < n(2); ++k)
        ps->Add(lo + (Vec3(Real(i), Real(j), Real(k)) + Vec3::Constant(Real(0.5))) * h,
                Vec3::Zero(), rho * h * h * h, h * h * h, material, object);
}

// A model with no gravity and walls only at the outermost `bound` cells.
inline Model WeightlessModel(int resolution) {
  Model m;
  m.resolution = Vec3i::Constant(resolution);
  m.dx = Real(1) / Real(resolution);
  m.gravity.setZero();
  return m;
}

}  // namespace mpm::testing
