// Admission: what a validated scene will cost, estimated before any particle is sampled or
// any engine array allocated, and compared with the limits (scene_limits.h).
//
// Inputs are cheap: the scene and its loaded meshes (loading is fast; filling is not). Per
// object (field objects[i]):
// - particles, an upper bound never below the count BuildScene samples:
//   lattice fill (primitives, meshes' VOLUME): at most the lattice cells visited; for
//     primitives also at most vol(K + B_r) / s^3 (Steiner's formula over the exact volume, the
//     placed local box's area and edges, r = (sqrt(3) / 2)(1 + jitter) s: every kept point's
//     lattice cube lies within r of it, and the cubes are disjoint), the smaller of the two;
//   SURFACE: 2 area / s^2 + 64 (the target is area / s^2; disks 0.78 s apart pack at most 1.9
//     per s^2 in a plane), at most the sampler's candidate count;
//   VERTICES: the vertex count.
// - lattice_cells: cells the volume sampler visits (ceil(extent / s) per axis of its region).
// - blocks: 4^3-node grid blocks the particles can occupy (sparse_grid.h), at most the
//   domain's blocks.
// Scene totals in bytes (all upper-bound style, from the array layouts):
// - engine: per particle, Particles' arrays twice (state and the solver's permutation
//   scratch), the sparse grid's per-particle scratch, and the builder's double positions;
// - grid: per block, its nodes and bookkeeping; per domain block, one table entry;
// - frame: one frame of float32 positions and the scene's attributes (the frame store's copy);
// - mesher: when meshing, the density field's blocks and scatter buffers over the particles'
//   bounds (surface/density_field.h);
// - colliders: the signed distance fields of mesh colliders (scene_colliders.h).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "base/status.h"
#include "geometry/tri_mesh.h"
#include "mpm/v1/scene.pb.h"
#include "scene/scene_limits.h"

namespace mpm {

struct ObjectEstimate {
  Eigen::AlignedBox3d bounds;      // ObjectWorldBounds (m)
  double spacing = 0;              // particle spacing (m)
  std::uint64_t particles = 0;     // upper bound
  std::uint64_t lattice_cells = 0; // 0 for SURFACE and VERTICES
  std::uint64_t blocks = 0;        // grid blocks its particles can occupy
};

struct SceneEstimate {
  std::vector<ObjectEstimate> objects;  // indexed like scene.objects
  std::uint64_t particles = 0;          // sum over objects
  std::uint64_t blocks = 0;             // sum over objects, at most the domain's blocks
  std::uint64_t engine_bytes = 0, grid_bytes = 0, frame_bytes = 0, mesher_bytes = 0;
  std::uint64_t collider_bytes = 0;
  std::uint64_t bytes() const {
    return engine_bytes + grid_bytes + frame_bytes + mesher_bytes + collider_bytes;
  }
};

// Estimates the cost of `scene` (already valid: ValidateScene). meshes[i] is object i's mesh
// as loaded, before placement (ignored for primitives); meshes.size() == objects_size().
// INVALID_ARGUMENT when an object's spacing is out of range (ObjectSpacing).
Status EstimateScene(const v1::Scene& scene, const std::vector<TriMesh>& meshes,
                     SceneEstimate* estimate);

// EstimateScene, then every problem, one per line:
// - INVALID_ARGUMENT "objects[i]: its transformed bounding box ... reaches outside the domain
//   ..." when the box passes a face of the domain [0, extent] by more than one spacing;
// - RESOURCE_EXHAUSTED "objects[i].sampling: about N particles (estimate) above the limit M"
//   (i: the object where the running total passes max_particles), "objects[i]: the lattice at
//   spacing s m has N cells, above the limit M" (kMaxLatticeCells), "scene: about N bytes of
//   memory (estimate: ...) above the limit M" (max_session_memory).
// The code is INVALID_ARGUMENT if any line is, else RESOURCE_EXHAUSTED. `estimate` may be null.
// collider_meshes[i], when given, is collider i's placed mesh (empty for other shapes): its
// field's bytes count as collider_bytes, its surface (when output) as frame_bytes.
Status AdmitScene(const v1::Scene& scene, const std::vector<TriMesh>& meshes,
                  const SceneLimits& limits, SceneEstimate* estimate,
                  const std::vector<TriMesh>* collider_meshes = nullptr);

}  // namespace mpm
