// mpm.v1.Scene -> core Model + initial State (scene/scene_setup.h).
//
// Validates first (scene_validation.h), then finds meshes (mesh_resolver.h), loads them
// (geometry/mesh_loader.h), admits the scene (admission.h: estimates against the limits, and
// objects outside the domain, before any sampling), samples particles (geometry/sampling.h) and checks what only the
// particles can tell: that they lie inside the domain and that there are not too many.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/cancel.h"
#include "base/status.h"
#include "geometry/tri_mesh.h"
#include "mpm/v1/scene.pb.h"
#include "scene/mesh_resolver.h"
#include "scene/scene_limits.h"
#include "scene/scene_setup.h"

namespace mpm {

struct SceneBuildOptions {
  // Folder of the scene file: relative mesh paths are looked up here first ("" = cwd).
  std::string scene_dir;
  // Further folders to search, in order (--mesh-path, then $MPM_MESH_PATH).
  std::vector<std::string> mesh_path;
  SceneLimits limits;
  // Messages and warnings name a mesh file by the path the scene gave (Object.mesh.path), never
  // by the folder it was found in or the candidates looked at: the daemon's folders stay its own.
  bool name_meshes_as_given = false;
  // Interrupt check passed to the particle samplers (base/cancel.h; empty: none). When it
  // answers true BuildScene ends with CANCELLED.
  CancelFn cancelled;
};

// The build in its three steps, for a caller that takes them at different times (the daemon
// plans and admits before it answers CreateSession, then samples in the session):
//   Plan    validation, the model (materials too), time, output and object names: no files,
//           microseconds;
//   Admit   meshes loaded (files or embedded bytes) and the cost estimate against the limits
//           (admission.h); no sampling, no engine arrays. Frees the embedded mesh bytes;
//   Sample  the particles (options.cancelled interrupts it): the initial state.
// Each step requires the one before it (INTERNAL otherwise); each runs once.
class SceneBuilder {
 public:
  SceneBuilder(v1::Scene scene, SceneBuildOptions options);

  Status Plan();
  // After Plan: model (one material per object), frames, output and object names; no particles.
  const SceneSetup& plan() const { return plan_; }
  Status Admit(std::vector<std::string>* warnings);
  // `cancelled`, when given, replaces options.cancelled.
  Status Sample(SceneSetup* setup, std::vector<std::string>* warnings, CancelFn cancelled = {});

 private:
  // Warns when a viscous fluid's substep bound rho dx^2 / (6 mu) is below the fixed dt.
  void WarnViscousStep(std::vector<std::string>* warnings) const;
  enum class Step { kNew, kPlanned, kAdmitted, kSampled };
  v1::Scene scene_;
  SceneBuildOptions options_;
  Step step_ = Step::kNew;
  SceneSetup plan_;
  std::vector<TriMesh> meshes_;      // per object, as loaded (empty for primitives)
  std::vector<std::string> sources_; // per object, the mesh's name in messages
  std::vector<double> densities_;    // per object, kg/m^3
  std::vector<TriMesh> collider_meshes_;  // per collider, placed (empty for other shapes)
};

// Plan, Admit and Sample in one call. `warnings` receives non-fatal notes (e.g. an open mesh
// filled through its winding number).
Status BuildScene(const v1::Scene& scene, const SceneBuildOptions& options, SceneSetup* setup,
                  std::vector<std::string>* warnings);

// Objects BuildScene has begun to sample in this process, all calls together: the work
// counter that tests read to check that a refused scene sampled nothing.
std::int64_t SamplerRuns();

}  // namespace mpm
