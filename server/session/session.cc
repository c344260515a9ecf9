#include "session/session.h"

namespace mpm {

const char* SessionStateName(SessionState state) {
  switch (state) {
    case SessionState::kQueued: return "QUEUED";
    case SessionState::kRunning: return "RUNNING";
    case SessionState::kPaused: return "PAUSED";
    case SessionState::kCompleted: return "COMPLETED";
    case SessionState::kFailed: return "FAILED";
    case SessionState::kCancelled: return "CANCELLED";
  }
  return "UNKNOWN";
}

std::vector<SessionObject> DescribeObjects(const SceneSetup& setup) {
  std::vector<SessionObject> objects(setup.object_names.size());
  for (std::size_t o = 0; o < objects.size(); ++o) {
    objects[o].name = setup.object_names[o];
    if (o < setup.object_materials.size()) objects[o].material = setup.object_materials[o];
  }
  const Particles& p = setup.state.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    SessionObject& obj = objects[p.object[k]];
    if (obj.particles++ == 0) obj.material_model = MaterialTypeName(setup.model.materials[p.material[k]].type);
  }
  return objects;
}

}  // namespace mpm
