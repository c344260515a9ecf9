// The MLS-MPM solver loop: Step(model, dt, state, workspace) is one substep,
// bin -> P2G -> grid update -> G2P; AdvanceFrame runs the substeps of one frame.
//
// Results depend only on (Model, State): the Workspace holds scratch buffers reused across
// substeps (so memory is touched once) and timing figures, never anything that changes results.
#pragma once

#include <cstdint>
#include <vector>

#include "base/cancel.h"
#include "base/status.h"
#include "core/collider.h"
#include "core/model.h"
#include "core/sparse_grid.h"
#include "core/state.h"

namespace mpm {

// Wall-clock seconds spent in each stage, summed over substeps since the last Reset().
struct StageTimes {
  double bin = 0, p2g = 0, grid = 0, g2p = 0;
  std::int64_t substeps = 0;
  void Reset() { *this = StageTimes{}; }
  double total() const { return bin + p2g + grid + g2p; }
};

struct Workspace {
  SparseGrid grid;
  Particles sort_scratch;  // buffers for re-sorting particles by block
  std::vector<std::uint32_t> sort_order;
  // P2G, the grid update and G2P run as one pass (ParticleToGridToParticle: same results,
  // data reused while in cache), timed as StageTimes::p2g; false runs them as three stages,
  // so that each one's time can be measured apart.
  bool fuse_transfers = true;
  Real max_speed = 0;  // m/s after the last substep's G2P
  ColliderPoses colliders;  // the colliders' poses of the current substep
  StageTimes times;

  // Bytes its buffers have allocated (the grid, the sort scratch).
  std::size_t bytes() const {
    return grid.bytes() + sort_scratch.bytes() + sort_order.capacity() * sizeof(std::uint32_t);
  }
};

// One substep of length dt (s). Preconditions: ValidateModel and ValidateState hold.
// Returns ABORTED naming the substep, material and particle if a value became non-finite or a
// particle moved more than model.runaway_cells cells; the state is then not to be used.
Status Step(const Model& model, double dt, State* state, Workspace* workspace);

// Largest P-wave (or sound) speed over particles, m/s: sqrt(modulus h / rho) with the snow
// hardening h at the particle's Jp.
double MaxWaveSpeed(const Model& model, const State& state);

// Largest kinematic viscosity mu / rho over the particles of viscous fluids, m^2/s (0: none).
double MaxKinematicViscosity(const Model& model, const State& state);

// k of the viscous step bound dt <= rho dx^2 / (k mu) = dx^2 / (k nu): explicit diffusion on a
// 3D grid is stable below dx^2 / (2 d nu), d = 3.
inline constexpr double kViscousStepFactor = 6;

// Largest stable dt (s) for the CFL policy: min(dt_max, cfl dx / max_speed,
// wave_cfl dx / max_wave_speed, dx^2 / (kViscousStepFactor max_viscosity)). The wave speed and
// viscosity (m^2/s) are taken once per frame (hardening changes slowly), the particle speed
// every substep.
double CflTimeStep(const Model& model, Real max_speed, double max_wave_speed,
                   double max_viscosity = 0);

// Re-sorts the particle arrays by grid block, blocks in space order (SparseGrid::SpatialOrder);
// results of later substeps depend on this order, so it is part of the deterministic schedule
// (AdvanceFrame calls it at each frame start).
void SortParticlesByBlock(const Model& model, State* state, Workspace* workspace);

// Advances one frame of model.frame_dt seconds, first sorting the particles by block. Fixed
// policy: ceil(frame_dt / dt) equal substeps (seed: 84 of 99.2 us for dt = 1e-4 and 1/120 s
// frames). CFL policy: substeps spread evenly over what remains of the frame, recomputed each
// substep. On success state->frame has advanced by one and state->time == frame * frame_dt.
// `cancelled` (base/cancel.h) is asked between substeps; true ends the frame with CANCELLED.
Status AdvanceFrame(const Model& model, State* state, Workspace* workspace,
                    const CancelFn& cancelled = nullptr);

}  // namespace mpm
