#include "geometry/sampling.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "base/message_text.h"
#include "geometry/counter_hash.h"

namespace mpm {
namespace {

// Cells per axis of a lattice of `spacing` over `extent`.
long long LatticeCells(double extent, double spacing) {
  return std::max(0LL, static_cast<long long>(std::ceil(extent / spacing - 1e-6)));
}

// Hash grid key of integer cell coordinates (21 bits each, wrapped; collisions cost time only).
std::uint64_t CellKey(long long i, long long j, long long k) {
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  return (std::uint64_t(i) & kMask) << 42 | (std::uint64_t(j) & kMask) << 21 |
         (std::uint64_t(k) & kMask);
}

}  // namespace

InsideFn InsideBox(const Eigen::AlignedBox3d& box) {
  return [box](const Vec3d& p) { return box.contains(p); };
}

InsideFn InsideSphere(Vec3d centre, double radius) {
  return [centre, radius](const Vec3d& p) { return (p - centre).squaredNorm() <= radius * radius; };
}

InsideFn InsideCylinder(Vec3d base_centre, Vec3d axis_unit, double radius, double height) {
  const Vec3d axis = axis_unit.normalized();
  return [base_centre, axis, radius, height](const Vec3d& p) {
    const Vec3d d = p - base_centre;
    const double t = d.dot(axis);
    return t >= 0 && t <= height && (d - t * axis).squaredNorm() <= radius * radius;
  };
}

Status SampleLattice(const Eigen::AlignedBox3d& bounds, double spacing, double jitter,
                     std::uint64_t seed, const InsideFn& inside, std::vector<Vec3d>* points,
                     const CancelFn& cancelled) {
  points->clear();
  if (bounds.isEmpty() || !(spacing > 0)) return Status::Ok();
  const Vec3d extent = bounds.sizes();
  const long long nx = LatticeCells(extent(0), spacing), ny = LatticeCells(extent(1), spacing),
                  nz = LatticeCells(extent(2), spacing);
  const long long rows = nx * ny;
  const double amplitude = jitter * spacing;  // offset = (u - 1/2) * amplitude per axis
  // Each row (i, j) fills its own vector; rows are joined in order afterwards.
  std::vector<std::vector<Vec3d>> row_points(rows);
  const long long slab = cancelled ? std::max(1LL, kSamplingSlabCells / std::max(nz, 1LL))
                                   : std::max(rows, 1LL);
  for (long long first = 0; first < rows; first += slab) {
    if (Interrupted(cancelled)) return CancelledError("cancelled while sampling");
    const long long last = std::min(rows, first + slab);
#pragma omp parallel for schedule(dynamic, 16)
    for (long long row = first; row < last; ++row) {
      const long long i = row / ny, j = row % ny;
      std::vector<Vec3d>& out = row_points[row];
      for (long long k = 0; k < nz; ++k) {
        Vec3d p = bounds.min() + spacing * Vec3d(i + 0.5, j + 0.5, k + 0.5);
        if (amplitude > 0) {
          const std::uint64_t h = CounterHash(seed, i, j, k);
          for (int a = 0; a < 3; ++a) p(a) += (UnitDouble(SplitMix64(h + a)) - 0.5) * amplitude;
        }
        if (inside(p)) out.push_back(p);
      }
    }
  }
  std::size_t total = 0;
  for (const auto& r : row_points) total += r.size();
  points->reserve(total);
  for (const auto& r : row_points) points->insert(points->end(), r.begin(), r.end());
  return Status::Ok();
}

Status SampleMeshVolume(const TriMesh& mesh, double spacing, double jitter, std::uint64_t seed,
                        std::vector<Vec3d>* points, std::vector<std::string>* warnings,
                        const CancelFn& cancelled) {
  points->clear();
  auto warn = [&](std::string w) {
    if (warnings != nullptr) warnings->push_back(std::move(w));
  };
  if (!(spacing > 0) || !std::isfinite(spacing))
    return InvalidArgumentError("spacing must be > 0, got " + FormatNumber(spacing));
  if (!(jitter >= 0 && jitter < 1))
    return InvalidArgumentError("jitter must be in [0, 1), got " + FormatNumber(jitter));

  // Open meshes fill too, where w > 1/2: Jacobson, Kavan and Sorkine-Hornung 2013, "Robust
  // inside-outside segmentation using generalized winding numbers", section 3.1, the discrete
  // w(p) = sum over triangles f of Omega_f(p) / (4 pi) (geometry/winding_number.h). w is exactly
  // 1 inside and 0 outside a closed mesh ("a perfect segmentation for watertight input", their
  // abstract) and varies smoothly across a hole, so the level 1/2 closes holes; for closed
  // meshes the test below is the one used before open meshes were accepted.
  const MeshCheck check = CheckMesh(mesh);
  if (check.triangles == 0) return InvalidArgumentError("mesh has no triangles to fill");
  if (check.boundary_edges > 0) {
    warn("open mesh (" + std::to_string(check.boundary_edges) +
         " boundary edges): filled where its winding number exceeds 1/2");
  }
  if (check.non_manifold_edges > 0) {
    warn("mesh has " + std::to_string(check.non_manifold_edges) +
         " non-manifold edges; filled where the winding number exceeds 0.5");
  }
  if (check.signed_volume < 0) warn("mesh is inside-out (negative signed volume); filled anyway");

  const WindingNumber winding(mesh);
  if (winding.triangles() == 0) return InvalidArgumentError("mesh has no triangles to fill");
  const Eigen::AlignedBox3d& box = winding.bounds();
  const Vec3d extent = box.sizes();
  const double cells = double(LatticeCells(extent(0), spacing)) *
                       double(LatticeCells(extent(1), spacing)) *
                       double(LatticeCells(extent(2), spacing));
  if (cells > double(kMaxLatticeCells)) {
    return {StatusCode::kResourceExhausted,
            "volume fill at spacing " + FormatNumber(spacing) + " needs " + FormatNumber(cells) +
                " lattice cells, over the limit of " + std::to_string(kMaxLatticeCells)};
  }
  if (Status s = SampleLattice(
          box, spacing, jitter, seed,
          [&winding](const Vec3d& p) { return std::abs(winding(p)) > 0.5; }, points, cancelled);
      !s.ok())
    return s;
  if (points->empty())
    return InvalidArgumentError("no particles: the shape is thinner than the spacing");
  return Status::Ok();
}

Status SampleMeshSurface(const TriMesh& mesh, double spacing, std::uint64_t seed,
                         std::vector<Vec3d>* points, const CancelFn& cancelled) {
  points->clear();
  if (!(spacing > 0)) return Status::Ok();
  // Cumulative area over the valid triangles.
  std::vector<int> tris;
  std::vector<double> cumulative;
  double area = 0;
  const auto n = static_cast<long long>(mesh.vertices.size());
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    if ((f.array() < 0).any() || (f.cast<long long>().array() >= n).any()) continue;
    const Vec3d& a = mesh.vertices[f(0)];
    const double a_t = 0.5 * (mesh.vertices[f(1)] - a).cross(mesh.vertices[f(2)] - a).norm();
    if (!(a_t > 0) || !std::isfinite(a_t)) continue;
    area += a_t;
    tris.push_back(t);
    cumulative.push_back(area);
  }
  if (tris.empty()) return Status::Ok();
  const double candidates_wanted =
      std::ceil(kSurfaceCandidatesPerCell * area / (spacing * spacing));
  const std::size_t candidates =
      static_cast<std::size_t>(std::min(candidates_wanted, double(kMaxSurfaceCandidates)));

  // Dart throwing: keep a candidate unless a kept point is within `radius`; grid cell = radius.
  const double radius = kSurfaceRadiusFactor * spacing, radius2 = radius * radius;
  const double inv_cell = 1 / radius;
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  for (std::size_t c = 0; c < candidates; ++c) {
    if (c % kSamplingSlabCandidates == 0 && Interrupted(cancelled)) {
      points->clear();
      return CancelledError("cancelled while sampling");
    }
    const std::uint64_t h = CounterHash(seed, c);
    const double pick = UnitDouble(SplitMix64(h)) * area;
    const std::size_t slot = std::min<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        tris.size() - 1);
    const Eigen::Vector3i& f = mesh.triangles[tris[slot]];
    // Uniform on the triangle: sqrt(u1) along the median, u2 across.
    const double s = std::sqrt(UnitDouble(SplitMix64(h + 1))), u2 = UnitDouble(SplitMix64(h + 2));
    const Vec3d p = (1 - s) * mesh.vertices[f(0)] + s * (1 - u2) * mesh.vertices[f(1)] +
                    s * u2 * mesh.vertices[f(2)];
    const Eigen::Array3d q = (p * inv_cell).array().floor();
    const long long ci = static_cast<long long>(q(0)), cj = static_cast<long long>(q(1)),
                    ck = static_cast<long long>(q(2));
    bool free = true;
    for (int di = -1; di <= 1 && free; ++di)
      for (int dj = -1; dj <= 1 && free; ++dj)
        for (int dk = -1; dk <= 1 && free; ++dk) {
          const auto it = grid.find(CellKey(ci + di, cj + dj, ck + dk));
          if (it == grid.end()) continue;
          for (int other : it->second) {
            if ((points->at(other) - p).squaredNorm() < radius2) {
              free = false;
              break;
            }
          }
        }
    if (!free) continue;
    grid[CellKey(ci, cj, ck)].push_back(static_cast<int>(points->size()));
    points->push_back(p);
  }
  return Status::Ok();
}

}  // namespace mpm
