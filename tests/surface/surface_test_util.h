// Helpers for the surface tests: mesh checks (through io's CheckMesh), lattice balls and the
// exact continuous density of a set of particles.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "core/types.h"
#include "geometry/tri_mesh.h"
#include "surface/surface_mesh.h"

namespace mpm::testing {

inline TriMesh ToTriMesh(const SurfaceMesh& m) {
  TriMesh t;
  for (const auto& v : m.vertices) t.vertices.push_back(v.cast<double>());
  for (const auto& f : m.triangles)
    t.triangles.emplace_back(static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2]));
  return t;
}

struct Topology {
  MeshCheck check;
  long long euler = 0;           // V - E + F
  std::size_t misoriented = 0;   // directed edges used twice or without their reverse
  std::size_t duplicates = 0;    // vertices at the same position as an earlier one
  std::size_t unused = 0;        // vertices no triangle references
  bool closed_manifold() const {
    return check.closed() && misoriented == 0 && check.degenerate_triangles == 0;
  }
};

inline Topology Analyse(const SurfaceMesh& m) {
  Topology t;
  t.check = CheckMesh(ToTriMesh(m));
  t.euler = static_cast<long long>(t.check.vertices) - static_cast<long long>(t.check.edges) +
            static_cast<long long>(t.check.triangles);
  auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; };
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * m.triangles.size());
  std::vector<char> used(m.vertices.size(), 0);
  for (const auto& f : m.triangles)
    for (int e = 0; e < 3; ++e) {
      ++directed[key(f[e], f[(e + 1) % 3])];
      used[f[e]] = 1;
    }
  for (const auto& [edge, uses] : directed)
    if (uses != 1 || !directed.count(key(std::uint32_t(edge), std::uint32_t(edge >> 32))))
      ++t.misoriented;
  std::vector<std::tuple<float, float, float>> sorted;
  for (const auto& v : m.vertices) sorted.emplace_back(v(0), v(1), v(2));
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 1; i < sorted.size(); ++i) t.duplicates += sorted[i] == sorted[i - 1];
  for (char u : used) t.unused += !u;
  return t;
}

// 1D quadratic B-spline N(u), support |u| < 1.5 (bspline_weights.h).
inline double BSpline(double u) {
  u = std::abs(u);
  if (u < 0.5) return 0.75 - u * u;
  if (u < 1.5) return 0.5 * (1.5 - u) * (1.5 - u);
  return 0;
}

// Positions c + spacing * (i, j, k) for integers i, j, k with |offset| <= radius.
inline std::vector<Vec3> LatticeBall(const Vec3d& c, double radius, double spacing) {
  std::vector<Vec3> x;
  const int n = static_cast<int>(std::ceil(radius / spacing));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Vec3d d = spacing * Vec3d(i, j, k);
        if (d.norm() <= radius) x.push_back((c + d).cast<Real>());
      }
  return x;
}

// The exact continuous density sum_p N((x_p - x) / h) at x of the lattice ball above
// (only its up to 4^3 lattice points near x contribute).
inline double LatticeBallDensity(const Vec3d& c, double radius, double spacing, double h,
                                 const Vec3d& x) {
  const Vec3d g = (x - c) / spacing;
  const double reach = 1.5 * h / spacing;
  double rho = 0;
  for (int i = static_cast<int>(std::floor(g(0) - reach)); i <= std::ceil(g(0) + reach); ++i)
    for (int j = static_cast<int>(std::floor(g(1) - reach)); j <= std::ceil(g(1) + reach); ++j)
      for (int k = static_cast<int>(std::floor(g(2) - reach)); k <= std::ceil(g(2) + reach); ++k) {
        const Vec3d d = spacing * Vec3d(i, j, k);
        if (d.norm() > radius) continue;
        const Vec3d p = (c + d).cast<Real>().cast<double>();
        rho += BSpline((p(0) - x(0)) / h) * BSpline((p(1) - x(1)) / h) * BSpline((p(2) - x(2)) / h);
      }
  return rho;
}

// Radius where the exact density of the lattice ball crosses `iso` along direction `dir`
// (bisection between the ball radius and radius + 2 h).
inline double IsoRadius(const Vec3d& c, double radius, double spacing, double h, double iso,
                        const Vec3d& dir) {
  double lo = radius - h, hi = radius + 2.5 * h;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (LatticeBallDensity(c, radius, spacing, h, c + mid * dir) >= iso ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// A resting layer: `layers` layers of a 40 x 40 lattice at spacing s on the floor y = 0 from
// (0.2, 0.2), each coordinate jittered by up to 0.15 s (seeded).
inline std::vector<Vec3> RestingLayer(double s, int layers) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.15 * s, 0.15 * s);
  std::vector<Vec3> x;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 40; ++k)
      for (int l = 0; l < layers; ++l)
        x.push_back(Vec3(Real(0.2 + (i + 0.5) * s + jitter(rng)), Real((l + 0.5) * s + jitter(rng)),
                         Real(0.2 + (k + 0.5) * s + jitter(rng))));
  return x;
}

// Lowest and highest y of the upward-facing vertices of a RestingLayer's mesh, 6 spacings
// away from its edges.
inline std::pair<float, float> TopHeightRange(const SurfaceMesh& mesh, double s) {
  float lo = 1, hi = 0;
  const float edge_lo = 0.2f + 6 * float(s), edge_hi = float(0.2 + 40 * s) - 6 * float(s);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    if (mesh.normals[v].y() < 0.5f || p.y() < float(s)) continue;
    if (p.x() < edge_lo || p.x() > edge_hi || p.z() < edge_lo || p.z() > edge_hi) continue;
    lo = std::min(lo, p.y());
    hi = std::max(hi, p.y());
  }
  return {lo, hi};
}

// n nearly uniform unit directions (Fibonacci sphere).
inline std::vector<Vec3d> SphereDirections(int n) {
  std::vector<Vec3d> d;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (i + 0.5) * 2.0 / n, r = std::sqrt(1 - z * z), phi = golden * i;
    d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return d;
}

}  // namespace mpm::testing
