// What a scene becomes: the engine's Model and initial State, plus what the service needs to
// run and describe it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/scene_defaults.h"
#include "core/state.h"
#include "geometry/tri_mesh.h"

namespace mpm {

struct OutputSettings {
  bool velocity = false, material = false, object = false;  // per-particle attributes
  bool meshing = false;
  int mesh_resolution = defaults::kMeshResolution;  // mesh cells along the longest axis
  enum class Kernel { kParticles, kSeed, kAnisotropic };
  Kernel kernel = Kernel::kParticles;               // output.surface.kernel
  double surface_radius = defaults::kSurfaceRadius; // kernel size, multiple of the particle spacing
  double surface_iso = defaults::kSurfaceIso;       // fraction of the rest density
  double iso_level = defaults::kIsoLevel;           // SEED: rho_base (seed 3.1)
  int mesh_smoothing = defaults::kMeshSmoothing;    // Taubin iterations (0: off)
};

struct SceneSetup {
  Model model;
  State state;
  std::vector<std::string> object_names;      // indexed by Particles::object
  std::vector<std::string> object_materials;  // material name per object
  std::vector<std::string> collider_names;    // per model.colliders entry
  std::vector<bool> collider_output;          // per collider: its surface goes out with frames
  // Per collider: a mesh collider's placed mesh (world coordinates at time 0, its shape frame)
  // when its surface goes out with frames; empty otherwise (and in a plan). What frames show.
  std::vector<TriMesh> collider_meshes;
  std::int64_t frames = defaults::kFrames;
  OutputSettings output;
};

}  // namespace mpm
