// Fuzz target: a scene file as a remote client sends it, through what the daemon does before any
// particle is sampled (scene/scene_builder.cc): JSON parse, ValidateScene, embedded meshes
// loaded (LoadMeshBytes, small limits), AdmitScene. Input: the JSON text. Objects with a mesh
// path are not loaded (no file is read); such scenes stop after validation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_limits.h"
#include "geometry/mesh_loader.h"
#include "scene/admission.h"
#include "scene/scene_json.h"
#include "scene/scene_validation.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mpm;
  v1::Scene scene;
  if (!ParseSceneJson(std::string(reinterpret_cast<const char*>(data), size), "scene", &scene).ok())
    return 0;
  SceneLimits limits;
  limits.max_mesh_triangles = fuzz::SmallMeshLimits().max_triangles;
  if (!ValidateScene(scene, limits).ok()) return 0;

  MeshLoadLimits mesh_limits = fuzz::SmallMeshLimits();
  std::vector<TriMesh> meshes(scene.objects_size());
  std::vector<std::string> warnings;
  for (int i = 0; i < scene.objects_size(); ++i) {
    const v1::Object& o = scene.objects(i);
    if (o.shape_case() != v1::Object::kMesh) continue;
    if (!o.mesh().path().empty()) return 0;
    if (!LoadMeshBytes(o.mesh().data(), o.mesh().format(), mesh_limits, &meshes[i], &warnings).ok())
      return 0;
  }
  SceneEstimate estimate;
  AdmitScene(scene, meshes, limits, &estimate);
  return 0;
}
