#include "scene/scene_objects.h"

#include "core/material.h"

namespace mpm {

std::vector<SceneObject> DescribeObjects(const SceneSetup& setup) {
  std::vector<SceneObject> objects(setup.object_names.size());
  for (std::size_t o = 0; o < objects.size(); ++o) {
    objects[o].name = setup.object_names[o];
    if (o < setup.object_materials.size()) objects[o].material = setup.object_materials[o];
  }
  const Particles& p = setup.state.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    SceneObject& obj = objects[p.object[k]];
    if (obj.particles++ == 0) obj.material_model = MaterialTypeName(setup.model.materials[p.material[k]].type);
  }
  // A plan (scene_builder.h) has no particles yet but one material per object.
  if (p.size() == 0)
    for (std::size_t o = 0; o < objects.size() && o < setup.model.materials.size(); ++o)
      objects[o].material_model = MaterialTypeName(setup.model.materials[o].type);
  return objects;
}

std::vector<SceneCollider> DescribeColliders(const SceneSetup& setup) {
  std::vector<SceneCollider> colliders(setup.collider_names.size());
  for (std::size_t c = 0; c < colliders.size(); ++c) {
    colliders[c].name = setup.collider_names[c];
    if (c < setup.model.colliders.size()) colliders[c].shape = ColliderShapeName(setup.model.colliders[c].shape);
    colliders[c].output_mesh = c >= setup.collider_output.size() || setup.collider_output[c];
  }
  return colliders;
}

std::vector<std::string> ShownColliderNames(const std::vector<SceneCollider>& colliders) {
  std::vector<std::string> names;
  for (const SceneCollider& c : colliders)
    if (c.output_mesh) names.push_back(c.name);
  return names;
}

}  // namespace mpm
