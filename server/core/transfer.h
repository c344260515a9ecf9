// Particle-grid transfers of MLS-MPM (seed sections 2.1 and 2.3; Hu et al. 2018, "A moving
// least squares material point method with displacement discontinuity and two-way rigid body
// coupling", eq. 16-17, 29).
//
// Both run in parallel with OpenMP and give bitwise identical results for any thread count:
// P2G scatters each particle block into a per-thread buffer and adds it to the grid, layers of
// one parity at a time, so each node sums its sources in a fixed order (see sparse_grid.h);
// G2P only reads the grid.
#pragma once

#include <cstdint>
#include <limits>

#include "core/collider.h"
#include "core/model.h"
#include "core/particles.h"
#include "core/sparse_grid.h"

namespace mpm {

// The first particle (lowest index) found with a non-finite or runaway value in a stage.
struct ParticleFault {
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t particle = kNone;
  const char* what = "";  // e.g. "non-finite deformation gradient"
  bool any() const { return particle != kNone; }
  void Merge(const ParticleFault& other) {
    if (other.particle < particle) *this = other;
  }
};

// P2G. For elastic and snow particles updates F <- (I + dt C) F (seed 2.1, eq. 2) and, for snow,
// projects plasticity (constitutive/snow.h). Then scatters to every stencil node i
//   m_i  += w_ip m_p
//   mv_i += w_ip (m_p v_p + (m_p C_p - (4 dt / dx^2) V0_p P(F_p) F_p^T) (x_i - x_p))
// (seed 2.1, eq. 3-4). `grid` must have been rebuilt on the particles' current positions.
// With `update_grid`, each block layer then gets the grid update (grid_update.h) as soon as
// all its sources are in, while it is in cache, so the nodes hold velocities as after
// UpdateGrid(model, dt, grid, colliders).
ParticleFault ParticleToGrid(const Model& model, Real dt, Particles* particles, SparseGrid* grid,
                             bool update_grid = false, const ColliderPoses* colliders = nullptr);

struct GridToParticleResult {
  Real max_speed = 0;  // m/s, largest |v_p| after the update
  ParticleFault fault;
  void Merge(const GridToParticleResult& other) {
    if (other.max_speed > max_speed) max_speed = other.max_speed;
    fault.Merge(other.fault);
  }
};

// G2P (seed 2.3): v_p = sum w_ip v_i, C_p = (4 / dx^2) sum w_ip v_i (x_i - x_p)^T,
// x_p += dt v_p, and for fluid J_p <- (1 + dt tr C_p) J_p (seed 2.1 (1)). Positions are kept
// at least one cell inside the domain so every stencil stays on the grid. With `colliders`, a
// particle that ends inside one is first moved back onto its surface (ProjectOutOfColliders,
// at colliders->end).
GridToParticleResult GridToParticle(const Model& model, Real dt, const SparseGrid& grid,
                                    Particles* particles,
                                    const ColliderPoses* colliders = nullptr);

// ParticleToGrid with the grid update, then GridToParticle, in one parallel region: each odd
// block layer's G2P runs right after its P2G and the update of the grid layers it reads, while
// its particles and those nodes are in cache; the even layers' G2P runs last. Results equal
// the two calls'. Returns P2G's fault; *g2p gets G2P's result.
ParticleFault ParticleToGridToParticle(const Model& model, Real dt, Particles* particles,
                                       SparseGrid* grid, GridToParticleResult* g2p,
                                       const ColliderPoses* colliders = nullptr);

}  // namespace mpm
