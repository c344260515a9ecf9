#include "scene/admission.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "base/message_text.h"
#include "base/problems.h"
#include "core/particles.h"
#include "core/scene_defaults.h"
#include "core/sparse_grid.h"
#include "geometry/sampling.h"
#include "scene/object_geometry.h"
#include "scene/scene_colliders.h"
#include "surface/density_field.h"

namespace mpm {
namespace {

// Bytes per particle: Particles' arrays (particles.h) twice (state, Permute scratch), the
// sparse grid's per-particle scratch (keys_, bases_, visit_, order_ and the sort order), and
// the builder's Vec3d positions.
constexpr std::uint64_t kParticleArrayBytes = 2 * sizeof(Vec3) + 2 * sizeof(Mat3) + 4 * sizeof(Real) +
                                              2 * sizeof(std::uint16_t) + sizeof(std::uint32_t);
constexpr std::uint64_t kEngineBytesPerParticle =
    2 * kParticleArrayBytes + sizeof(std::uint64_t) + sizeof(std::uint16_t) +
    3 * sizeof(std::uint32_t) + sizeof(Vec3d);
// Bytes per grid block: its nodes, its coordinate, sources, first source, parity scratch, slot
// lists, and a particle block record.
constexpr std::uint64_t kGridBytesPerBlock =
    kBlockNodes * sizeof(GridNode) + sizeof(Vec3i) + 8 * sizeof(std::int32_t) +
    4 * sizeof(std::int32_t) + sizeof(SparseGrid::ParticleBlock);
// Bytes per density block: float nodes and its (W + 2)^3 float scatter buffer.
constexpr std::uint64_t kFieldBytesPerBlock =
    (kFieldBlockNodes + (kFieldBlockWidth + 2) * (kFieldBlockWidth + 2) * (kFieldBlockWidth + 2)) *
    sizeof(float);
// Bytes per block of a particle kernel's coarse field beyond that: SplatInOrder's z-copies
// where its blocks are dense.
constexpr std::uint64_t kZCopyBytesPerBlock = kFieldZCopyFloats * sizeof(float);
// Frame bytes per particle: float32 positions; + velocities, + uint16 material / object ids.
constexpr std::uint64_t kFramePositionBytes = 3 * sizeof(float);

std::uint64_t Saturate(double x) {
  return x >= 1.8e19 ? std::uint64_t(1.8e19) : std::uint64_t(std::ceil(std::max(0.0, x)));
}

// Blocks of `width` nodes, node i at i * h, that points in `box` reach with the quadratic
// stencil (base floor(x / h - 0.5), two more nodes), clamped to `table` blocks per axis.
std::uint64_t BlocksOver(const Eigen::AlignedBox3d& box, double h, int width, const Vec3i& table) {
  double n = 1;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(box.min()(a) / h - 0.5), hi = std::floor(box.max()(a) / h - 0.5) + 2;
    const double b = std::floor(hi / width) - std::floor(lo / width) + 1;
    n *= std::clamp(b, 1.0, double(table(a)));
  }
  return Saturate(n);
}

// Lattice cells of SampleLattice over `box`: ceil(extent / spacing - 1e-6) per axis.
double LatticeCells(const Eigen::AlignedBox3d& box, double spacing) {
  double n = 1;
  for (int a = 0; a < 3; ++a) n *= std::max(1.0, std::ceil(box.sizes()(a) / spacing - 1e-6));
  return n;
}

// Steiner bound for a primitive: vol(K + B_r) <= V + S r + M r^2 + 4/3 pi r^3 with V exact and
// S, M of the placed local box (a parallelepiped containing the convex K: S and M are
// monotone over convex sets; M = pi (l1 + l2 + l3) for any parallelepiped).
double PrimitiveParticleBound(const v1::Object& o, double spacing, double jitter) {
  const Eigen::Matrix3d l = ObjectPlacement(o, nullptr).linear;
  const Vec3d size = PrimitiveLocalBounds(o).sizes();
  const double det = std::abs(l.determinant());
  double volume = 0;
  switch (o.shape_case()) {
    case v1::Object::kBox: volume = size.prod(); break;
    case v1::Object::kSphere: volume = 4.0 / 3 * M_PI * std::pow(o.sphere().radius(), 3); break;
    default: volume = M_PI * std::pow(o.cylinder().radius(), 2) * o.cylinder().height();
  }
  Vec3d e[3];
  for (int a = 0; a < 3; ++a) e[a] = l.col(a) * size(a);
  const double area = 2 * (e[0].cross(e[1]).norm() + e[1].cross(e[2]).norm() + e[2].cross(e[0]).norm());
  const double mean = M_PI * (e[0].norm() + e[1].norm() + e[2].norm());
  const double r = std::sqrt(3.0) / 2 * (1 + jitter) * spacing;
  const double dilated = volume * det + area * r + mean * r * r + 4.0 / 3 * M_PI * r * r * r;
  return dilated / (spacing * spacing * spacing);
}

// Area (m^2) of `mesh` placed by `place`.
double PlacedArea(const TriMesh& mesh, const Placement& place) {
  double area = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec3d a = place.linear * mesh.vertices[t(0)];
    area += (place.linear * mesh.vertices[t(1)] - a).cross(place.linear * mesh.vertices[t(2)] - a).norm() / 2;
  }
  return area;
}

}  // namespace

Status EstimateScene(const v1::Scene& scene, const std::vector<TriMesh>& meshes,
                     SceneEstimate* estimate) {
  *estimate = SceneEstimate{};
  const SceneGrid grid = SceneGridOf(scene.domain());
  Vec3i domain_blocks;
  for (int a = 0; a < 3; ++a) domain_blocks(a) = (grid.cells(a) + 1 + kBlockWidth - 1) / kBlockWidth;
  for (int i = 0; i < scene.objects_size(); ++i) {
    const v1::Object& o = scene.objects(i);
    const std::string field = "objects[" + std::to_string(i) + "]";
    ObjectEstimate e;
    if (Status s = ObjectSpacing(o, field, grid.dx, &e.spacing); !s.ok()) return s;
    const TriMesh* mesh = o.has_mesh() ? &meshes[i] : nullptr;
    e.bounds = ObjectWorldBounds(o, mesh);
    const double jitter = o.sampling().has_jitter() ? o.sampling().jitter() : defaults::kJitter;
    const v1::Sampling::Mode mode = o.sampling().mode();
    if (mesh != nullptr && mode == v1::Sampling::VERTICES) {
      e.particles = mesh->vertices.size();
    } else if (mesh != nullptr && mode == v1::Sampling::SURFACE) {
      const double area = PlacedArea(*mesh, ObjectPlacement(o, mesh));
      const double candidates = std::min(std::ceil(kSurfaceCandidatesPerCell * area / (e.spacing * e.spacing)),
                                         double(kMaxSurfaceCandidates));
      e.particles = Saturate(std::min(candidates, 2 * area / (e.spacing * e.spacing) + 64));
    } else if (mesh != nullptr) {
      const double cells = LatticeCells(e.bounds, e.spacing);
      e.lattice_cells = Saturate(cells);
      e.particles = e.lattice_cells;
    } else {
      const double cells = LatticeCells(PrimitiveLatticeBounds(o), e.spacing);
      e.lattice_cells = Saturate(cells);
      e.particles = Saturate(std::min(cells, PrimitiveParticleBound(o, e.spacing, jitter)));
    }
    e.blocks = BlocksOver(e.bounds, grid.dx, kBlockWidth, domain_blocks);
    estimate->particles += e.particles;
    estimate->blocks += e.blocks;
    estimate->objects.push_back(e);
  }
  const std::uint64_t table = std::uint64_t(domain_blocks.prod());
  estimate->blocks = std::min(estimate->blocks, table);
  const std::uint64_t n = estimate->particles;
  estimate->engine_bytes = n * kEngineBytesPerParticle;
  estimate->grid_bytes = estimate->blocks * kGridBytesPerBlock + table * sizeof(std::int32_t);

  // One frame: positions and the scene's attributes.
  std::uint64_t per_frame = kFramePositionBytes;
  for (int a : scene.output().attributes())
    per_frame += a == v1::Output::VELOCITY ? 3 * sizeof(float) : sizeof(std::uint16_t);
  estimate->frame_bytes = n * per_frame;

  // Mesher: density blocks over each object's bounds (h = longest extent / mesh resolution).
  if (scene.output().meshing()) {
    const int res = scene.output().surface().has_resolution() ? int(scene.output().surface().resolution())
                    : scene.output().has_mesh_resolution() ? int(scene.output().mesh_resolution())
                                                           : defaults::kMeshResolution;
    const double h = grid.extent().maxCoeff() / res;
    Vec3i field_table;
    for (int a = 0; a < 3; ++a)
      field_table(a) = int(std::ceil(grid.extent()(a) / h / kFieldBlockWidth)) + 3;
    // The particle kernel: a field per object at node spacing a = radius * spacing, and the
    // mesh grid's field reaching 3.5 a beyond the particles (surface/mesher.h).
    const v1::Output::Surface& surface = scene.output().surface();
    const bool particle_kernel = surface.kernel() != v1::Output::Surface::SEED &&
                                 surface.kernel() != v1::Output::Surface::ANISOTROPIC;
    const double radius = surface.has_radius() ? surface.radius() : defaults::kSurfaceRadius;
    std::uint64_t blocks = 0, kernel_bytes = 0;
    for (const ObjectEstimate& e : estimate->objects) {
      Eigen::AlignedBox3d bounds = e.bounds;
      if (surface.kernel() == v1::Output::Surface::ANISOTROPIC && e.spacing > 0) {
        // The mesh grid's field over the ellipsoids' reach (at most R * 2^(2/3)), and per
        // particle its kernel (40 bytes), its copy (12), its grid cell (4) and up to 8 block
        // list entries (32).
        bounds.min().array() -= 1.6 * radius * e.spacing;
        bounds.max().array() += 1.6 * radius * e.spacing;
        kernel_bytes += e.particles * 88;
      }
      if (particle_kernel && e.spacing > 0) {
        const double a = radius * e.spacing;
        Vec3i coarse_table;
        for (int k = 0; k < 3; ++k) coarse_table(k) = int(std::ceil(grid.extent()(k) / a / kFieldBlockWidth)) + 3;
        const std::uint64_t coarse = std::min(BlocksOver(e.bounds, a, kFieldBlockWidth, coarse_table),
                                              std::uint64_t(coarse_table.prod()));
        kernel_bytes += coarse * (kFieldBytesPerBlock + kZCopyBytesPerBlock) +
                        std::uint64_t(coarse_table.prod()) * sizeof(std::int32_t);
        bounds.min().array() -= 3.5 * a;
        bounds.max().array() += 3.5 * a;
      }
      blocks += BlocksOver(bounds, h, kFieldBlockWidth, field_table);
    }
    blocks = std::min(blocks, std::uint64_t(field_table.prod()));
    estimate->mesher_bytes = blocks * kFieldBytesPerBlock + kernel_bytes +
                             std::uint64_t(field_table.prod()) * sizeof(std::int32_t) +
                             n * sizeof(std::uint32_t);
  }
  return Status::Ok();
}

Status AdmitScene(const v1::Scene& scene, const std::vector<TriMesh>& meshes,
                  const SceneLimits& limits, SceneEstimate* estimate,
                  const std::vector<TriMesh>* collider_meshes) {
  SceneEstimate local;
  SceneEstimate& e = estimate != nullptr ? *estimate : local;
  if (Status s = EstimateScene(scene, meshes, &e); !s.ok()) return s;
  const SceneGrid grid = SceneGridOf(scene.domain());
  if (collider_meshes != nullptr)
    for (std::size_t i = 0; i < collider_meshes->size(); ++i) {
      const TriMesh& mesh = (*collider_meshes)[i];
      if (mesh.triangles.empty()) continue;
      const MeshCheck check = CheckMesh(mesh);
      e.collider_bytes += EstimateColliderFieldBytes(check.bounds, check.area, grid.dx);
      // Its surface in every frame kept (frame store): positions and normals, triangles.
      const v1::Collider& c = scene.colliders(int(i));
      if (c.has_output_mesh() ? c.output_mesh() : defaults::kColliderOutputMesh)
        e.frame_bytes += mesh.vertices.size() * 6 * sizeof(float) +
                         mesh.triangles.size() * 3 * sizeof(std::uint32_t);
    }
  const Eigen::AlignedBox3d domain(Vec3d::Zero(), grid.extent());
  Problems invalid, over_limit;
  std::uint64_t running = 0;
  bool particles_reported = false;
  for (std::size_t i = 0; i < e.objects.size(); ++i) {
    const ObjectEstimate& o = e.objects[i];
    const std::string field = "objects[" + std::to_string(i) + "]";
    // Outside the domain: the box passes a face by more than one spacing.
    const Vec3d margin = Vec3d::Constant(o.spacing);
    if (!((o.bounds.min() + margin).array() >= domain.min().array()).all() ||
        !((o.bounds.max() - margin).array() <= domain.max().array()).all()) {
      const Vec3d lo = o.bounds.min(), hi = o.bounds.max(), extent = domain.max();
      invalid.Check(false, field,
                    "its transformed bounding box [" + FormatNumbers({lo.data(), 3}) + "] to [" +
                        FormatNumbers({hi.data(), 3}) + "] m reaches outside the domain [0 0 0] to [" +
                        FormatNumbers({extent.data(), 3}) +
                        "] m, so particles would lie outside the domain (check transform.translation and scale)");
    }
    if (o.lattice_cells > kMaxLatticeCells)
      over_limit.Check(false, field,
                       "the lattice at spacing " + FormatNumber(o.spacing) + " m has " +
                           FormatNumber(double(o.lattice_cells)) + " cells, above the limit " +
                           FormatNumber(double(kMaxLatticeCells)));
    running += o.particles;
    if (running > limits.max_particles && !particles_reported) {
      particles_reported = true;
      over_limit.Check(false, field + ".sampling",
                       "about " + FormatNumber(double(running)) +
                           " particles (estimate) above the limit " + FormatNumber(double(limits.max_particles)));
    }
  }
  if (e.bytes() > limits.max_session_memory)
    over_limit.Check(false, "scene",
                     "about " + FormatNumber(double(e.bytes())) + " bytes of memory (estimate: engine " +
                         FormatNumber(double(e.engine_bytes)) + ", grid " + FormatNumber(double(e.grid_bytes)) +
                         ", frame " + FormatNumber(double(e.frame_bytes)) + ", mesher " +
                         FormatNumber(double(e.mesher_bytes)) + ", colliders " +
                         FormatNumber(double(e.collider_bytes)) + ") above the limit " +
                         FormatNumber(double(limits.max_session_memory)));
  if (!invalid.empty()) {
    for (const std::string& line : over_limit.lines()) invalid.Add(line);
    return invalid.ToStatus();
  }
  if (Status s = over_limit.ToStatus(); !s.ok()) return {StatusCode::kResourceExhausted, s.message()};
  return Status::Ok();
}

}  // namespace mpm
