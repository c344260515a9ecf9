// Particle state in structure-of-arrays form. Every array has one entry per particle.
//
// The solver keeps the arrays sorted by grid block (it re-sorts at each frame start), so that
// threads write disjoint memory and neighbours share cache lines; `id` is each particle's
// index in the scene's original order, the order in which frames are shown to users.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace mpm {

struct Particles {
  std::vector<Vec3> x;              // position (m), world frame, inside the domain
  std::vector<Vec3> v;              // velocity (m/s)
  std::vector<Mat3> c;              // APIC affine velocity matrix C (1/s)
  std::vector<Mat3> f;              // deformation gradient F (elastic, snow; identity for fluid)
  std::vector<Real> jp;             // plastic state: volume ratio Jp (snow, sand), 1 + the
                                    // accumulated plastic strain (plasticine); 1 otherwise
  std::vector<Real> j;              // volume ratio J = V / V0 (fluid; 1 otherwise)
  std::vector<Real> mass;           // mass (kg)
  std::vector<Real> vol0;           // initial volume V0 (m^3)
  std::vector<std::uint16_t> material;  // index into Model::materials
  std::vector<std::uint16_t> object;    // index of the scene object the particle came from
  std::vector<std::uint32_t> id;        // index in the scene's original order (a permutation)

  std::size_t size() const { return x.size(); }
  // Bytes the arrays have allocated (capacities).
  std::size_t bytes() const;

  // Appends one particle with F = I, C = 0, J = Jp = 1 and the next id.
  void Add(const Vec3& position, const Vec3& velocity, Real particle_mass, Real volume,
           std::uint16_t material_id, std::uint16_t object_id);

  // Reorders every array so that entry i becomes the former entry order[i]. `scratch` holds
  // buffers reused between calls (pass the same object each time).
  void Permute(const std::vector<std::uint32_t>& order, Particles* scratch);
};

}  // namespace mpm
