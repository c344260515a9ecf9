#include "core/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/constitutive/snow.h"
#include "core/grid_update.h"
#include "core/transfer.h"

namespace mpm {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

Status BlowUp(const Model& model, const State& state, const ParticleFault& fault) {
  const Particles& ps = state.particles;
  const std::uint32_t p = fault.particle;
  const Material& mat = model.materials[ps.material[p]];
  std::ostringstream s;
  s << "blow-up at substep " << state.substep + 1 << " (t = " << state.time << " s): "
    << fault.what << " on particle " << p << " (material " << mat.name << " ["
    << MaterialTypeName(mat.type) << "], object " << ps.object[p] << ", x = ("
    << ps.x[p].transpose() << "), |v| = " << ps.v[p].norm() << " m/s)";
  return AbortedError(s.str());
}

}  // namespace

Status Step(const Model& model, double dt, State* state, Workspace* ws) {
  const Real rdt = static_cast<Real>(dt);
  const auto t0 = Clock::now();
  ws->grid.Configure(model.resolution);
  ws->grid.Rebuild(state->particles.x, model.dx);
  const auto t1 = Clock::now();
  PosesAt(model.colliders, state->time, dt, &ws->colliders);
  const ColliderPoses* colliders = ws->colliders.empty() ? nullptr : &ws->colliders;
  GridToParticleResult g2p;
  const ParticleFault p2g_fault =
      ws->fuse_transfers
          ? ParticleToGridToParticle(model, rdt, &state->particles, &ws->grid, &g2p, colliders)
          : ParticleToGrid(model, rdt, &state->particles, &ws->grid, false);
  const auto t2 = Clock::now();
  if (p2g_fault.any()) return BlowUp(model, *state, p2g_fault);
  auto t3 = t2, t4 = t2;  // fused: all of it timed as P2G
  if (!ws->fuse_transfers) {
    UpdateGrid(model, rdt, &ws->grid, colliders);
    t3 = Clock::now();
    g2p = GridToParticle(model, rdt, ws->grid, &state->particles, colliders);
    t4 = Clock::now();
  }
  if (g2p.fault.any()) return BlowUp(model, *state, g2p.fault);

  ws->max_speed = g2p.max_speed;
  ws->times.bin += Seconds(t0, t1);
  ws->times.p2g += Seconds(t1, t2);
  ws->times.grid += Seconds(t2, t3);
  ws->times.g2p += Seconds(t3, t4);
  ws->times.substeps++;
  state->time += dt;
  state->substep++;
  return Status::Ok();
}

double MaxWaveSpeed(const Model& model, const State& state) {
  const Particles& ps = state.particles;
  const int n = static_cast<int>(ps.size());
  double c2 = 0;  // largest modulus * hardening / density
#pragma omp parallel for reduction(max : c2) schedule(static)
  for (int p = 0; p < n; ++p) {
    const Material& mat = model.materials[ps.material[p]];
    double modulus = mat.WaveModulus();
    if (mat.type == MaterialType::kSnow) modulus *= snow::Hardening(mat.hardening, ps.jp[p]);
    c2 = std::max(c2, modulus * ps.vol0[p] / ps.mass[p]);
  }
  return std::sqrt(c2);
}

double MaxKinematicViscosity(const Model& model, const State& state) {
  bool viscous = false;
  for (const Material& mat : model.materials) viscous |= mat.viscosity > 0;
  if (!viscous) return 0;
  const Particles& ps = state.particles;
  const int n = static_cast<int>(ps.size());
  double nu = 0;
#pragma omp parallel for reduction(max : nu) schedule(static)
  for (int p = 0; p < n; ++p) {
    const Material& mat = model.materials[ps.material[p]];
    if (mat.type == MaterialType::kFluid)
      nu = std::max(nu, double(mat.viscosity) * ps.vol0[p] / ps.mass[p]);
  }
  return nu;
}

double CflTimeStep(const Model& model, Real max_speed, double max_wave_speed,
                   double max_viscosity) {
  const TimeStepPolicy& t = model.time_step;
  double dt = t.dt_max;
  if (max_viscosity > 0)
    dt = std::min(dt, double(model.dx) * model.dx / (kViscousStepFactor * max_viscosity));
  if (max_speed > 0) dt = std::min(dt, t.cfl * model.dx / max_speed);
  if (max_wave_speed > 0) dt = std::min(dt, t.wave_cfl * model.dx / max_wave_speed);
  return dt;
}

void SortParticlesByBlock(const Model& model, State* state, Workspace* ws) {
  ws->grid.Configure(model.resolution);
  // Binned in index order, so the sort depends on the state alone (a run resumed from a
  // checkpoint sorts alike); after the permutation, index order is block order.
  ws->grid.ResetOrder();
  ws->grid.Rebuild(state->particles.x, model.dx);
  ws->grid.SpatialOrder(&ws->sort_order);
  state->particles.Permute(ws->sort_order, &ws->sort_scratch);
  ws->grid.ResetOrder();
}

Status AdvanceFrame(const Model& model, State* state, Workspace* ws, const CancelFn& cancelled) {
  SortParticlesByBlock(model, state, ws);
  const double frame_start = double(state->frame) * model.frame_dt;
  const double frame_end = double(state->frame + 1) * model.frame_dt;
  const TimeStepPolicy& policy = model.time_step;

  if (policy.mode == TimeStepMode::kFixed) {
    // Equal substeps no longer than dt; the 1e-9 keeps 1/120 / (1/1200) at exactly 10.
    const auto n = static_cast<std::int64_t>(std::ceil(model.frame_dt / policy.dt - 1e-9));
    const double dt = model.frame_dt / double(n);
    for (std::int64_t i = 0; i < n; ++i) {
      if (cancelled && cancelled()) return CancelledError("cancelled between substeps");
      state->time = frame_start + double(i) * dt;
      if (Status s = Step(model, dt, state, ws); !s.ok()) return s;
    }
  } else {
    // Speeds from the state alone, so a run resumed from a checkpoint steps identically.
    Real max_speed = 0;
    for (const Vec3& v : state->particles.v) max_speed = std::max(max_speed, v.norm());
    const double wave_speed = MaxWaveSpeed(model, *state);
    const double viscosity = MaxKinematicViscosity(model, *state);
    state->time = frame_start;
    while (frame_end - state->time > 1e-12 * model.frame_dt) {
      if (cancelled && cancelled()) return CancelledError("cancelled between substeps");
      const double dt_stable = CflTimeStep(model, max_speed, wave_speed, viscosity);
      if (!(dt_stable >= policy.dt_min)) {
        std::ostringstream s;
        s << "blow-up at substep " << state->substep + 1 << " (t = " << state->time
          << " s): stable time step " << dt_stable << " s is below dt_min " << policy.dt_min
          << " s (max speed " << max_speed << " m/s)";
        return AbortedError(s.str());
      }
      const double remaining = frame_end - state->time;
      const double dt = remaining / std::ceil(remaining / dt_stable - 1e-9);
      if (Status s = Step(model, dt, state, ws); !s.ok()) return s;
      max_speed = ws->max_speed;
    }
  }
  state->frame++;
  state->time = frame_end;
  return Status::Ok();
}

}  // namespace mpm
