#include "geometry/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "geometry/boundary_caps.h"
#include "geometry/triangle_bvh.h"
#include "geometry/winding_number.h"

namespace mpm {
namespace {

constexpr int kB = DistanceGrid::kBrick;
constexpr int kBrickPoints = kB * kB * kB;
constexpr double kMaxIndex = double(std::numeric_limits<std::int32_t>::max());
// brick_index while building: a brick that is not a candidate (else: its candidate slot).
constexpr std::int32_t kFar = -3;
// Components up to this many take the exact winding number sum (O(T) each) rather than the
// hierarchy (about 35 such sums to build).
constexpr std::size_t kExactComponents = 16;

// The lattice of the header: its origin (before rounding to Real) and bricks per axis, as
// doubles so that an absurd h cannot overflow before it is refused.
struct Layout {
  Vec3d origin;
  Vec3d bricks;
  double total() const { return bricks.prod(); }
};

Layout LayOut(const Eigen::AlignedBox3d& bounds, double h, double band) {
  const double pad = std::max(band, kB * h);
  Layout layout;
  layout.origin = bounds.min() - Vec3d::Constant(pad);
  for (int a = 0; a < 3; ++a)
    layout.bricks(a) = std::max(1.0, std::ceil(((bounds.sizes()(a) + 2 * pad) / h + 1) / kB));
  return layout;
}

bool ValidSpacing(double h, double band) {
  return std::isfinite(h) && std::isfinite(band) && h > 0 && band >= h;
}

// Local point i of a brick: (i / kBrick^2, i / kBrick % kBrick, i % kBrick).
Eigen::Vector3i LocalPoint(int i) { return {i / (kB * kB), i / kB % kB, i % kB}; }
// The local point (kBrick / 2 on each axis) whose sign a sign-only brick takes.
constexpr int kSignPoint = (kB / 2) * kB * kB + (kB / 2) * kB + kB / 2;

// The lattice and what a build reads of it.
struct Lattice {
  Vec3d origin;
  double h = 0, band = 0;
  Eigen::Vector3i bricks;
  std::int64_t Brick(const Eigen::Vector3i& b) const {
    return (std::int64_t(b.x()) * bricks.y() + b.y()) * bricks.z() + b.z();
  }
  Eigen::Vector3i BrickAt(std::int64_t index) const {
    const std::int64_t yz = std::int64_t(bricks.y()) * bricks.z();
    return {int(index / yz), int(index / bricks.z() % bricks.y()), int(index % bricks.z())};
  }
  Vec3d Point(const Eigen::Vector3i& brick, int i) const {
    return origin + h * (kB * brick + LocalPoint(i)).cast<double>();
  }
};

// Marks kCandidate in *brick_index every brick meeting a valid triangle's bounding box grown
// by band (rounded outward to whole lattice points).
constexpr std::int32_t kCandidate = -4;
void MarkCandidates(const TriMesh& mesh, const Lattice& lattice, std::vector<std::int32_t>* brick_index) {
  const Eigen::Vector3i last_point = kB * lattice.bricks - Eigen::Vector3i::Ones();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
    Eigen::AlignedBox3d box;
    for (int c = 0; c < 3; ++c) box.extend(mesh.vertices[t(c)]);
    const Vec3d lo = ((box.min() - lattice.origin).array() - lattice.band) / lattice.h;
    const Vec3d hi = ((box.max() - lattice.origin).array() + lattice.band) / lattice.h;
    Eigen::Vector3i first, last;
    for (int a = 0; a < 3; ++a) {
      first(a) = int(std::clamp(std::floor(lo(a)), 0.0, double(last_point(a)))) / kB;
      last(a) = int(std::clamp(std::ceil(hi(a)), 0.0, double(last_point(a)))) / kB;
    }
    for (int x = first.x(); x <= last.x(); ++x)
      for (int y = first.y(); y <= last.y(); ++y)
        for (int z = first.z(); z <= last.z(); ++z) (*brick_index)[lattice.Brick({x, y, z})] = kCandidate;
  }
}

// Distances (clamped to band) from the points of one brick to the nearest triangle of `bvh`,
// each query bounded by the distance to the previous point's nearest triangle.
void BrickDistances(const TriangleBvh& bvh, const Lattice& lattice, const Eigen::Vector3i& brick,
                    float* distance) {
  const double band2 = lattice.band * lattice.band;
  int last = -1;
  for (int i = 0; i < kBrickPoints; ++i) {
    const Vec3d p = lattice.Point(brick, i);
    const double bound = last >= 0 ? std::min(band2, bvh.TriangleDistance2(p, last)) : band2;
    int nearest;
    const double d2 = bvh.NearestDistance2(p, bound, &nearest);
    if (nearest >= 0) last = nearest;
    distance[i] = float(std::min(std::sqrt(d2), lattice.band));
  }
}

struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t Find(std::int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  // The smaller root wins: the sets do not depend on the order of the joins.
  void Join(std::int32_t a, std::int32_t b) {
    a = Find(a), b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

Status Cancelled() { return CancelledError("cancelled while building the mesh distance field"); }
Status TooLarge(const std::string& what) {
  return {StatusCode::kResourceExhausted, "mesh distance field: " + what};
}

// Runs body(slot) for slot in [0, count) in parallel, asking `cancelled` before each slab.
template <typename Body>
bool ForSlabs(std::size_t count, const CancelFn& cancelled, const Body& body) {
  for (std::size_t first = 0; first < count; first += kMeshDistanceSlabBricks) {
    if (Interrupted(cancelled)) return false;
    const auto last = std::int64_t(std::min(count, first + kMeshDistanceSlabBricks));
#pragma omp parallel for schedule(dynamic, 1)
    for (std::int64_t s = std::int64_t(first); s < last; ++s) body(std::size_t(s));
  }
  return true;
}

}  // namespace

Status BuildMeshDistance(const TriMesh& mesh, Real h, Real band, const CancelFn& cancelled,
                         DistanceGrid* out) {
  *out = DistanceGrid();
  if (!ValidSpacing(h, band))
    return InvalidArgumentError("mesh distance field: needs 0 < h <= band, finite (h " +
                                std::to_string(h) + ", band " + std::to_string(band) + ")");
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (!ValidTriangle(t, mesh.vertices.size())) continue;
    for (int c = 0; c < 3; ++c) {
      if (!mesh.vertices[t(c)].allFinite())
        return InvalidArgumentError("mesh distance field: vertex " + std::to_string(t(c)) +
                                    " is not finite");
      bounds.extend(mesh.vertices[t(c)]);
    }
  }
  if (bounds.isEmpty()) return InvalidArgumentError("mesh distance field: the mesh has no valid triangle");
  const Layout layout = LayOut(bounds, h, band);
  if (!(layout.total() <= kMaxIndex)) return TooLarge("the lattice needs more than 2^31 bricks");

  DistanceGrid grid;
  grid.h = h;
  grid.band = band;
  grid.origin = layout.origin.cast<Real>();
  grid.bricks = layout.bricks.cast<int>();
  const Lattice lattice{grid.origin.cast<double>(), double(grid.h), double(grid.band), grid.bricks};
  const auto total = std::int64_t(layout.total());
  grid.brick_index.assign(std::size_t(total), kFar);

  // Candidate bricks: near a triangle of the mesh or of its caps (boundary_caps.h), in order.
  const TriMesh caps = BoundaryCaps(mesh);
  MarkCandidates(mesh, lattice, &grid.brick_index);
  MarkCandidates(caps, lattice, &grid.brick_index);
  std::vector<std::int64_t> candidates;
  for (std::int64_t b = 0; b < total; ++b)
    if (grid.brick_index[b] == kCandidate) {
      grid.brick_index[b] = std::int32_t(candidates.size());
      candidates.push_back(b);
    }
  const std::size_t nc = candidates.size();
  if (double(nc) * kBrickPoints + double(total) > kMaxIndex)
    return TooLarge("the band needs more than 2^31 lattice points");

  // Per candidate point: the distance to the mesh (|phi|) and the clearance, the distance to
  // mesh or caps; both clamped to band.
  const TriangleBvh bvh(mesh), cap_bvh(caps);
  std::vector<float> distance(nc * kBrickPoints), clearance(nc * kBrickPoints);
  if (!ForSlabs(nc, cancelled, [&](std::size_t s) {
        const Eigen::Vector3i brick = lattice.BrickAt(candidates[s]);
        float* d = &distance[s * kBrickPoints];
        float* c = &clearance[s * kBrickPoints];
        BrickDistances(bvh, lattice, brick, d);
        if (cap_bvh.triangles() == 0) {
          std::copy(d, d + kBrickPoints, c);
          return;
        }
        BrickDistances(cap_bvh, lattice, brick, c);
        for (int i = 0; i < kBrickPoints; ++i) c[i] = std::min(c[i], d[i]);
      }))
    return Cancelled();

  // Regions of space away from mesh + caps, where its (integer) winding number is constant:
  // lattice edges p-q with clearance(p) + clearance(q) > h do not meet mesh + caps. Nodes:
  // each candidate point (slot * kBrickPoints + i), each other brick (nc * kBrickPoints + b),
  // whose points all have clearance >= band >= h.
  if (Interrupted(cancelled)) return Cancelled();
  const std::int64_t far_node = std::int64_t(nc) * kBrickPoints;
  DisjointSets sets(std::size_t(far_node + total));
  const float join = float(lattice.h * (1 + 1e-5));
  auto node_at = [&](const Eigen::Vector3i& point, float* c) -> std::int32_t {
    const std::int64_t b = lattice.Brick({point.x() / kB, point.y() / kB, point.z() / kB});
    const std::int32_t slot = grid.brick_index[b];
    if (slot == kFar) {
      *c = float(lattice.band);
      return std::int32_t(far_node + b);
    }
    const Eigen::Vector3i l = point - kB * (point / kB);
    const std::int32_t node = slot * kBrickPoints + l.x() * kB * kB + l.y() * kB + l.z();
    *c = clearance[node];
    return node;
  };
  const Eigen::Vector3i points = grid.points();
  for (std::size_t s = 0; s < nc; ++s) {
    const Eigen::Vector3i brick = lattice.BrickAt(candidates[s]);
    for (int i = 0; i < kBrickPoints; ++i) {
      const Eigen::Vector3i p = kB * brick + LocalPoint(i);
      const auto n = std::int32_t(s * kBrickPoints + i);
      for (int axis = 0; axis < 3; ++axis)
        for (int step : {1, -1}) {
          Eigen::Vector3i q = p;
          q(axis) += step;
          if (q(axis) < 0 || q(axis) >= points(axis)) continue;
          float cq;
          const std::int32_t m = node_at(q, &cq);
          // Edges between candidate points are visited from both ends; once is enough.
          if (step < 0 && m < far_node) continue;
          if (clearance[n] + cq > join) sets.Join(n, m);
        }
    }
  }
  for (std::int64_t b = 0; b < total; ++b) {
    if (grid.brick_index[b] != kFar) continue;
    const Eigen::Vector3i brick = lattice.BrickAt(b);
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3i next = brick;
      ++next(axis);
      if (next(axis) < grid.bricks(axis) && grid.brick_index[lattice.Brick(next)] == kFar)
        sets.Join(std::int32_t(far_node + b), std::int32_t(far_node + lattice.Brick(next)));
    }
  }

  // Each region's integer winding number, from its node of largest clearance (the first such):
  // round(w_mesh + w_caps) there.
  auto node_clearance = [&](std::int64_t node) {
    return node < far_node ? clearance[node] : float(lattice.band);
  };
  auto node_point = [&](std::int64_t node) {
    return node < far_node ? lattice.Point(lattice.BrickAt(candidates[node / kBrickPoints]),
                                           int(node % kBrickPoints))
                           : lattice.Point(lattice.BrickAt(node - far_node), kSignPoint);
  };
  // Parents are smaller than their children, so in node order each parent already holds its
  // region's index when its child is reached.
  std::vector<std::int32_t>& component = sets.parent;  // becomes each node's region index
  std::vector<std::int64_t> representative;
  for (std::int64_t node = 0; node < std::int64_t(component.size()); ++node) {
    const std::int32_t parent = component[node];
    if (parent == node) {
      component[node] = std::int32_t(representative.size());
      representative.push_back(node);
    } else {
      component[node] = component[parent];
      std::int64_t& r = representative[component[node]];
      if (node_clearance(node) > node_clearance(r)) r = node;
    }
  }
  const WindingNumber cap_winding(caps);
  std::optional<WindingNumber> winding;
  if (representative.size() > kExactComponents) winding.emplace(mesh);
  std::vector<int> region_winding(representative.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t r = 0; r < representative.size(); ++r) {
    const Vec3d p = node_point(representative[r]);
    const double w = winding ? (*winding)(p) : ExactWindingNumber(mesh, p);
    region_winding[r] = int(std::lround(w + cap_winding(p)));
  }

  // Inside where w_mesh = n - w_caps > 1/2. |w_caps| <= cap area / (4 pi clearance^2) (a
  // triangle's solid angle is at most its area over its distance squared), so below 1/2
  // the region's n decides alone.
  double cap_area = 0;
  for (const Eigen::Vector3i& t : caps.triangles)
    cap_area += 0.5 * (caps.vertices[t(1)] - caps.vertices[t(0)])
                          .cross(caps.vertices[t(2)] - caps.vertices[t(0)])
                          .norm();
  auto inside = [&](std::int64_t node, const Vec3d& p) {
    const int n = region_winding[component[node]];
    const double c = node_clearance(node);
    if (cap_area < 2 * std::numbers::pi * c * c) return n >= 1;
    return n - cap_winding(p) > 0.5;
  };
  std::vector<char> stored(nc);
  if (!ForSlabs(nc, cancelled, [&](std::size_t s) {
        float* d = &distance[s * kBrickPoints];
        stored[s] = std::any_of(d, d + kBrickPoints, [&](float v) { return v < float(lattice.band); });
        const Eigen::Vector3i brick = lattice.BrickAt(candidates[s]);
        const std::int64_t first = std::int64_t(s) * kBrickPoints;
        if (!stored[s]) {
          d[0] = inside(first + kSignPoint, lattice.Point(brick, kSignPoint)) ? -1 : 1;
          return;
        }
        for (int i = 0; i < kBrickPoints; ++i)
          if (inside(first + i, lattice.Point(brick, i))) d[i] = -d[i];
      }))
    return Cancelled();

  // The stored bricks' values, in brick order; every other brick's sign.
  std::size_t kept = 0;
  for (std::size_t s = 0; s < nc; ++s) {
    if (!stored[s]) {
      grid.brick_index[candidates[s]] =
          distance[s * kBrickPoints] < 0 ? DistanceGrid::kInside : DistanceGrid::kOutside;
      continue;
    }
    grid.brick_index[candidates[s]] = std::int32_t(kept * kBrickPoints);
    std::copy_n(distance.begin() + s * kBrickPoints, kBrickPoints, distance.begin() + kept * kBrickPoints);
    ++kept;
  }
  std::vector<float>().swap(clearance);
  grid.values.assign(distance.begin(), distance.begin() + kept * kBrickPoints);
  for (std::int64_t b = 0; b < total; ++b)
    if (grid.brick_index[b] == kFar) {
      const std::int64_t node = far_node + b;
      grid.brick_index[b] = inside(node, node_point(node)) ? DistanceGrid::kInside : DistanceGrid::kOutside;
    }
  *out = std::move(grid);
  return Status::Ok();
}

std::size_t EstimateMeshDistanceBytes(const Eigen::AlignedBox3d& bounds, double area, Real h,
                                      Real band) {
  if (bounds.isEmpty() || !ValidSpacing(h, band)) return 0;
  const double bricks = LayOut(bounds, h, band).total();
  const double brick = kB * double(h);
  const double r = double(band) + std::sqrt(3.0) * brick;
  const double shell = 2 * r * std::max(area, 0.0) + 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double near = std::min(bricks, std::ceil(shell / (brick * brick * brick)));
  // Per brick: brick_index, the candidate list (8), union-find parent (4); per candidate point:
  // distance, clearance, parent (4 each); the stored values once more (the result).
  const double bytes = 16 * bricks + kBrickPoints * (12 * near + 4 * near);
  return bytes >= double(std::numeric_limits<std::size_t>::max())
             ? std::numeric_limits<std::size_t>::max()
             : std::size_t(bytes);
}

}  // namespace mpm
