// Scenes built in code: the seed scene, a self-contained default scene and a dam break.
//
// These are what the engine's benchmark and the main job run until the scene format (proto
// Scene + JSON files) exists; they fill a core Model and initial State directly.
#pragma once

#include <string>
#include <vector>

#include "core/model.h"
#include "core/state.h"
#include "core/status.h"

namespace mpm {

struct SceneSetup {
  Model model;
  State state;
  std::vector<std::string> object_names;  // indexed by Particles::object
};

// Reads the "v x y z" lines of a Wavefront OBJ file (positions only).
Status ReadObjVertices(const std::string& path, std::vector<Vec3>* vertices);

// Directory of the seed meshes: `flag` if not empty, else $MPM_MESH_DIR, else ../shared/meshes.
std::string SeedMeshDir(const std::string& flag);

// The seed scene (seed section 1): one particle per mesh vertex, p_vol = (dx/2)^3, rho = 1, at
// 128^3, dt = 1e-4. Fluid bunny x1.5 at (0.5, 0.2, 0.5); elastic spot x0.1 at (0.3, 0.5, 0.5);
// snow armadillo x0.2 at (0.7, 0.5, 0.5); x = vertex * scale + offset. 41,379 particles.
// `resolution` other than 128 keeps dx = 1/128 and the particles, in a larger domain.
Status SeedScene(const std::string& mesh_dir, SceneSetup* scene, int resolution = 128);

// Self-contained demo at 64^3 with the CFL policy: a fluid column, an elastic ball and a snow
// block falling into a box, particles on a lattice at dx / 2 (8 per cell), rho = 1.
SceneSetup DefaultScene();

// Fluid dam break: a column of nx * ny * nz particles at spacing dx / 2 in the corner of a
// resolution^3 unit box, fixed dt = 1e-4.
SceneSetup DamBreak(const Vec3i& counts, int resolution);

// Appends particles on a lattice of spacing h (m) at cell centres inside an axis-aligned box
// [lo, hi] or a sphere, each of volume h^3 and mass rho h^3.
void FillBox(const Vec3& lo, const Vec3& hi, Real h, Real rho, std::uint16_t material,
             std::uint16_t object, Particles* particles);
void FillSphere(const Vec3& centre, Real radius, Real h, Real rho, std::uint16_t material,
                std::uint16_t object, Particles* particles);

}  // namespace mpm
