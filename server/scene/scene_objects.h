// The scene's objects described for people and files: name, material name, material model and
// particle count of each, in object-id order (Particles::object); the colliders' names and
// shapes in scene order. What a session reports (SessionInfo::objects, colliders) and an
// export manifest lists.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene_setup.h"

namespace mpm {

struct SceneObject {
  std::string name;            // the scene's object name
  std::string material;        // its material's name, e.g. "packed_snow"
  std::string material_model;  // that material's model: "fluid", "elastic", "snow", ...
  std::int64_t particles = 0;  // particles of the object in the initial state
};

// One entry per setup.object_names. An object without particles has an empty material_model,
// except in a plan (no particles at all), where object o's model is setup.model.materials[o].
std::vector<SceneObject> DescribeObjects(const SceneSetup& setup);

struct SceneCollider {
  std::string name;          // the scene's collider name
  std::string shape;         // ColliderShapeName: "plane", "box", "sphere", "cylinder", "mesh"
  bool output_mesh = true;   // frames carry its surface (Frame::collider_meshes)
};

// One entry per setup.collider_names (a plan's too).
std::vector<SceneCollider> DescribeColliders(const SceneSetup& setup);
// The names of those with output_mesh, in order: what Frame::collider_meshes holds.
std::vector<std::string> ShownColliderNames(const std::vector<SceneCollider>& colliders);

}  // namespace mpm
