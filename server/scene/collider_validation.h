// Validation of a scene's colliders (mpm.v1.Collider), part of ValidateScene.
#pragma once

#include <cstddef>
#include <set>
#include <string>

#include "base/problems.h"
#include "mpm/v1/scene.pb.h"
#include "scene/scene_limits.h"

namespace mpm {

// Most keyframes one collider may have.
inline constexpr int kMaxColliderKeys = 10000;

// Records every problem of scene.colliders in *p ("colliders[1].sphere.radius: -1 must be > 0"),
// limits in *over_limit. `names` holds the objects' names (colliders share their namespace)
// and receives the colliders'; *mesh_bytes adds the colliders' embedded mesh bytes.
void CheckColliders(Problems* p, Problems* over_limit, const v1::Scene& scene,
                    const SceneLimits& limits, std::set<std::string>* names,
                    std::size_t* mesh_bytes);

// The enum fields of the colliders (behavior), as ValidateSceneEnums checks.
void CheckColliderEnums(Problems* p, const v1::Scene& scene);

}  // namespace mpm
