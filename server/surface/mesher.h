// Particles -> surface meshes: a density field per group, marching cubes (marching_cubes.h),
// optional Taubin smoothing (taubin.h).
//
// The field follows the particles, not the mesh grid (SurfaceKernel::kParticles, the default):
// each group's particle volumes (spacing s, a lattice's V = s^3) are splatted with the quadratic
// B-spline onto a grid of node spacing a = radius * s (density_field.h), and that grid defines
// the smooth field phi(x) = sum_i c_i N(x / a - i), sampled on the mesh grid (cell h = longest
// extent / resolution) near its iso-surface only (DensityField::Resample). phi is a volume
// fraction: 1 inside a lattice at spacing s whatever h is, 1/2 half a spacing beyond its outer
// particles, so iso 0.5 puts the surface where the particles' volume ends. Its effective
// kernel (two B-splines) has a standard deviation of 0.71 a per axis and reaches 3 a: particles
// up to about 2 s apart merge into one surface; the mesh resolution changes how finely that
// surface is sampled, never its shape. The seed's kernel (kSeed, section 3.1) splats
// rho = sum_p w_ip on the mesh grid itself with iso_level on rho: its width is one mesh cell.
//
// Takes positions, not the solver: any span of points in the domain [0, extent] (m). One
// field per group (object ids or material ids, the caller picks), one mesh per group.
// Meshes are closed and manifold everywhere (also where particles touch the domain's faces:
// the field is 0 beyond its blocks, so the surface closes a few kernel widths outside), oriented
// outward (toward lower density), with unit normals (-grad phi by central differences; area-
// weighted face normals after smoothing); deterministic and identical for any thread count.
// Work is proportional to the particles and the blocks they occupy, not to the domain. A
// Mesher keeps all its buffers between calls: build every frame with the same object (and the
// same output meshes) so that memory is touched once.
//
// Interrupts: a CancelFn (base/cancel.h) passed to Build / BuildGroups is asked before each
// group, before each slab of kInterruptSlabBlocks blocks of the splat's, resampling's and
// marching cubes' passes (surface/slabs.h; kParticles' pass over the particles: before each run
// of 2^18 particles, DensityField::SplatInOrder), and before each smoothing iteration: the same
// calls, in the same order, for any thread count. When it answers true the call returns
// CANCELLED at once and leaves no partial output. Without one, nothing is asked.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/cancel.h"
#include "base/status.h"
#include "core/scene_defaults.h"
#include "core/types.h"
#include "surface/anisotropy.h"
#include "surface/density_field.h"
#include "surface/marching_cubes.h"
#include "surface/slabs.h"
#include "surface/surface_mesh.h"
#include "surface/taubin.h"

namespace mpm {

enum class SurfaceKernel {
  kParticles,    // sized by the particle spacing (see above)
  kSeed,         // the seed's: one mesh cell wide, iso_level on the raw sum
  kAnisotropic,  // Yu and Turk's ellipsoids (anisotropy.h), support radius * s, on the mesh grid
};

// Defaults: core/scene_defaults.h.
struct MesherOptions {
  SurfaceKernel kernel = SurfaceKernel::kParticles;
  int resolution = defaults::kMeshResolution;  // mesh cells along the domain's longest axis, >= 1
  // kParticles: kernel node spacing a = radius * s (> 0); kAnisotropic: the isotropic
  // support R = radius * s. Both: iso of phi (a fraction of the rest density, in (0, 1)),
  // s per group (m; a group without an entry, and Build, use particle_spacing; 0 there: one
  // mesh cell).
  double radius = defaults::kSurfaceRadius;
  double iso = defaults::kSurfaceIso;
  std::vector<double> group_spacing;
  double particle_spacing = 0;
  double iso_level = defaults::kIsoLevel;      // kSeed: rho_base (seed 3.1), > 0; rho is about 1
                                               // in a lattice of particles at spacing h
  int smoothing_iterations = defaults::kMeshSmoothing;  // Taubin iterations; 0 = off
  double taubin_lambda = defaults::kTaubinLambda;       // > 0
  double taubin_mu = defaults::kTaubinMu;               // < -lambda
};

// The particle spacing s of each group for MesherOptions::group_spacing: the cube root of its
// particles' mean volume (m^3; a lattice at spacing s has V = s^3), 0 for a group without
// particles. volume and group as BuildGroups' positions and group.
std::vector<double> GroupSpacing(std::span<const Real> volume, std::span<const std::uint16_t> group,
                                 int group_count);

// Seconds spent by the last Build / BuildGroups call, summed over groups.
struct MesherTimes {
  // kAnisotropic: `resample` is the kernels' estimation (before the splat).
  double group_sort = 0, splat = 0, resample = 0, marching_cubes = 0, smoothing = 0;
  double total() const { return group_sort + splat + resample + marching_cubes + smoothing; }
};

class Mesher {
 public:
  // `domain_extent` (m, every component > 0): the box [0, extent] the particles live in.
  // Out-of-range options are raised to the nearest valid value (resolution 1, radius 1e-3,
  // iso and iso_level 1e-9).
  Mesher(const Vec3& domain_extent, const MesherOptions& options);

  // One mesh of all positions (m). Positions outside the domain are clamped onto it;
  // non-finite ones are skipped. Interrupted: CANCELLED with `mesh` empty.
  Status Build(std::span<const Vec3> positions, SurfaceMesh* mesh,
               const CancelFn& cancelled = nullptr);

  // One mesh per group: meshes->size() becomes group_count and (*meshes)[g] is built from the
  // positions p with group[p] == g (group.size() == positions.size(), else the shorter
  // length counts; particles with group[p] >= group_count are ignored). A group without
  // particles gets an empty mesh (and no interrupt check). Positions are treated as in Build.
  // Interrupted: CANCELLED with `meshes` empty (size 0).
  Status BuildGroups(std::span<const Vec3> positions, std::span<const std::uint16_t> group,
                     int group_count, std::vector<SurfaceMesh>* meshes,
                     const CancelFn& cancelled = nullptr);

  const MesherOptions& options() const { return options_; }
  Real cell_size() const { return field_.cell_size(); }  // h (m) of the mesh grid
  // s (m) of group g: its group_spacing entry, else particle_spacing, else h.
  double GroupSpacing(int g) const;
  const MesherTimes& times() const { return times_; }
  // The field sampled on the mesh grid for the last mesh built (for tests and tools).
  const DensityField& field() const { return field_; }

 private:
  // False when interrupted (then `mesh` is empty).
  bool BuildOne(std::span<const Vec3> positions, std::span<const std::uint32_t> indices, int group,
                SurfaceMesh* mesh, const CancelFn& cancelled);

  double GroupSpacingFor(int g, Real h) const;

  MesherOptions options_;
  Vec3 extent_;
  DensityField field_;                // on the mesh grid
  std::vector<DensityField> kernel_;  // kParticles: per group, node spacing radius * s
  AnisotropyEstimator anisotropy_;    // kAnisotropic
  std::vector<Ellipsoid> ellipsoids_;
  MarchingCubes marching_cubes_;
  TaubinSmoother smoother_;
  MesherTimes times_;
  // Group sort scratch.
  std::vector<std::uint32_t> group_counts_;  // threads x groups
  std::vector<std::uint32_t> group_begin_;   // groups + 1
  std::vector<std::uint32_t> by_group_;      // particle indices sorted by group (stable)
};

}  // namespace mpm
