// What a session builds its scene from when it is created before the scene is built: the
// daemon answers CreateSession after the cheap checks, and the session's own thread does the
// rest (session_manager.h). No gRPC or proto types: the service fills the functions.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "base/cancel.h"
#include "base/status.h"
#include "scene/scene_setup.h"

namespace mpm {

struct SceneRecipe {
  // Model, frames, output and object names, no particles: what the session reports until the
  // scene is built.
  SceneSetup plan;
  // Loads what the scene needs and checks its estimated cost against the limits; no sampling.
  // Runs on the session's thread as soon as it is created, outside any run slot.
  std::function<Status(std::vector<std::string>* warnings)> admit;
  // Samples the initial state (*setup replaces the plan), polling `cancelled` (which blocks
  // while the session is paused). Runs in a run slot, while the session is BUILDING.
  std::function<Status(const CancelFn& cancelled, SceneSetup* setup,
                       std::vector<std::string>* warnings)>
      build;
};

}  // namespace mpm
