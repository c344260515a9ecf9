#include "core/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace mpm {

std::vector<ObjectStats> ComputeObjectStats(const State& state, std::size_t num_objects) {
  const Particles& ps = state.particles;
  std::vector<ObjectStats> stats(num_objects);
  for (ObjectStats& s : stats) {
    s.lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
    s.hi = -s.lo;
    s.mean_j = 0;
  }
  for (std::size_t p = 0; p < ps.size(); ++p) {
    if (ps.object[p] >= num_objects) continue;
    ObjectStats& s = stats[ps.object[p]];
    const double m = ps.mass[p];
    const Vec3d x = ps.x[p].cast<double>(), v = ps.v[p].cast<double>();
    // Fluid particles keep F = I and carry J; solids carry det F.
    const double j = double(ps.j[p]) * double(ps.f[p].determinant());
    s.particles++;
    s.mass += m;
    s.centroid += m * x;
    s.lo = s.lo.cwiseMin(x);
    s.hi = s.hi.cwiseMax(x);
    s.momentum += m * v;
    s.kinetic_energy += 0.5 * m * v.squaredNorm();
    s.max_speed = std::max(s.max_speed, v.norm());
    s.mean_j += m * j;
    s.finite = s.finite && std::isfinite(x.sum() + v.sum() + ps.c[p].sum() + ps.f[p].sum() +
                                         ps.j[p] + ps.jp[p]);
  }
  for (ObjectStats& s : stats) {
    if (s.mass > 0) {
      s.centroid /= s.mass;
      s.mean_j /= s.mass;
    } else {
      s.lo = s.hi = Vec3d::Zero();
      s.mean_j = 1;
    }
  }
  return stats;
}

}  // namespace mpm
