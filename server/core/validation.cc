#include "core/validation.h"

#include <cmath>
#include <string>
#include <vector>

#include "base/problems.h"

namespace mpm {
namespace {

bool Finite(double x) { return std::isfinite(x); }

}  // namespace

Status ValidateModel(const Model& m) {
  Problems p;
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a) {
    const std::string f = std::string("resolution.") + axes[a];
    p.Check(m.resolution(a) >= 8, f, m.resolution(a), "is below the minimum 8");
    p.Check(m.resolution(a) <= 4096, f, m.resolution(a), "is above the limit 4096");
    p.Check(2 * m.bound + 2 < m.resolution(a), "bound", m.bound,
            std::string("cells leave no interior on axis ") + axes[a]);
  }
  p.Check(Finite(m.dx) && m.dx > 0, "dx", m.dx, "must be a positive finite length");
  p.Check(m.bound >= 1, "bound", m.bound, "must be at least 1 cell");
  for (int w = 0; w < 6; ++w)
    p.Check(Finite(m.walls[w].friction) && m.walls[w].friction >= 0,
            "walls[" + std::to_string(w) + "].friction", m.walls[w].friction,
            "must be finite and >= 0");
  p.Check(m.gravity.allFinite(), "gravity", m.gravity.transpose(), "must be finite");
  const TimeStepPolicy& t = m.time_step;
  if (t.mode == TimeStepMode::kFixed) {
    p.Check(Finite(t.dt) && t.dt > 0, "time_step.dt", t.dt, "must be > 0");
  } else {
    p.Check(t.cfl > 0 && t.cfl <= 1, "time_step.cfl", t.cfl, "is outside (0, 1]");
    p.Check(t.wave_cfl > 0 && t.wave_cfl <= 1, "time_step.wave_cfl", t.wave_cfl,
            "is outside (0, 1]");
    p.Check(Finite(t.dt_max) && t.dt_max > 0, "time_step.dt_max", t.dt_max, "must be > 0");
    p.Check(t.dt_min > 0 && t.dt_min <= t.dt_max, "time_step.dt_min", t.dt_min,
            "must be in (0, dt_max]");
  }
  p.Check(Finite(m.frame_dt) && m.frame_dt > 0, "frame_dt", m.frame_dt, "must be > 0");
  p.Check(m.runaway_cells > 0, "runaway_cells", m.runaway_cells, "must be > 0");
  p.Check(!m.materials.empty() && m.materials.size() <= 65535, "materials", m.materials.size(),
          "entries: need 1 to 65535");
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    const Material& mat = m.materials[i];
    const std::string f = "materials[" + std::to_string(i) + "].";
    if (mat.type == MaterialType::kFluid) {
      p.Check(Finite(mat.bulk_modulus) && mat.bulk_modulus > 0, f + "bulk_modulus",
              mat.bulk_modulus, "must be > 0");
      p.Check(Finite(mat.viscosity) && mat.viscosity >= 0, f + "viscosity", mat.viscosity,
              "must be >= 0");
      continue;
    }
    p.Check(Finite(mat.youngs_modulus) && mat.youngs_modulus > 0, f + "youngs_modulus",
            mat.youngs_modulus, "must be > 0");
    p.Check(mat.poisson_ratio >= 0 && mat.poisson_ratio < 0.5, f + "poisson_ratio",
            mat.poisson_ratio, "is outside [0, 0.5)");
    if (mat.type == MaterialType::kSnow) {
      p.Check(Finite(mat.hardening) && mat.hardening >= 0, f + "hardening", mat.hardening,
              "must be >= 0");
      p.Check(mat.theta_c >= 0 && mat.theta_c < 1, f + "theta_c", mat.theta_c,
              "is outside [0, 1)");
      p.Check(Finite(mat.theta_s) && mat.theta_s >= 0, f + "theta_s", mat.theta_s,
              "must be >= 0");
    }
    if (mat.type == MaterialType::kSand) {
      p.Check(mat.friction_angle_deg > 0 && mat.friction_angle_deg <= 80, f + "friction_angle_deg",
              mat.friction_angle_deg, "is outside (0, 80]");
      p.Check(Finite(mat.cohesion) && mat.cohesion >= 0, f + "cohesion", mat.cohesion,
              "must be >= 0");
    }
    if (mat.type == MaterialType::kPlasticine) {
      p.Check(Finite(mat.yield_stress) && mat.yield_stress > 0, f + "yield_stress",
              mat.yield_stress, "must be > 0");
      p.Check(Finite(mat.plastic_hardening) && mat.plastic_hardening >= 0,
              f + "plastic_hardening", mat.plastic_hardening, "must be >= 0");
    }
  }
  return p.ToStatus();
}

Status ValidateState(const Model& model, const State& state) {
  const Particles& ps = state.particles;
  const std::size_t n = ps.size();
  Problems p;
  const bool sizes_ok = ps.v.size() == n && ps.c.size() == n && ps.f.size() == n &&
                        ps.jp.size() == n && ps.j.size() == n && ps.mass.size() == n &&
                        ps.vol0.size() == n && ps.material.size() == n && ps.object.size() == n &&
                        ps.id.size() == n;
  p.Check(sizes_ok, "particles", n, "positions but the other arrays differ in length");
  if (!sizes_ok) return p.ToStatus();
  const Vec3 lo = Vec3::Constant(Real(0.5) * model.dx);
  const Vec3 hi = (model.resolution.cast<Real>() - Vec3::Constant(Real(0.5))) * model.dx;
  int reported = 0;
  constexpr int kMaxReported = 20;
  for (std::size_t i = 0; i < n && reported < kMaxReported; ++i) {
    const std::string f = "particles[" + std::to_string(i) + "].";
    const bool inside = ps.x[i].allFinite() && (ps.x[i].array() >= lo.array()).all() &&
                        (ps.x[i].array() < hi.array()).all();
    const bool ok = inside && ps.material[i] < model.materials.size() && ps.mass[i] > 0 &&
                    ps.vol0[i] > 0 && ps.v[i].allFinite();
    if (ok) continue;
    ++reported;
    p.Check(inside, f + "x", ps.x[i].transpose(), "is outside the domain's interior");
    p.Check(ps.material[i] < model.materials.size(), f + "material", ps.material[i],
            "is not an index into materials");
    p.Check(ps.mass[i] > 0, f + "mass", ps.mass[i], "must be > 0");
    p.Check(ps.vol0[i] > 0, f + "vol0", ps.vol0[i], "must be > 0");
    p.Check(ps.v[i].allFinite(), f + "v", ps.v[i].transpose(), "must be finite");
  }
  return p.ToStatus();
}

}  // namespace mpm
