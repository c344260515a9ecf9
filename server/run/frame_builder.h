// State -> Frame: copies particle data into the scene's original particle order and, when the
// scene asks for it, builds one surface mesh per object; adds the surface of every collider
// whose output_mesh is set, at the frame's time (tessellated once, placed per frame). MATERIAL ids index the scene's
// distinct material names in order of first use by the objects. Keeps the mesher (and its buffers)
// across frames.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "base/cancel.h"
#include "base/status.h"
#include "core/state.h"
#include "frame/frame.h"
#include "scene/scene_setup.h"

namespace mpm {

class ColliderSurface;
class Mesher;

class FrameBuilder {
 public:
  // Keeps what it needs of `scene` (model extent, output settings, objects' materials, the
  // shown colliders and their rest surfaces).
  explicit FrameBuilder(const SceneSetup& scene);
  ~FrameBuilder();

  // Builds frame number state.frame at state.time into `frame`. `cancelled` (may be empty)
  // goes to the mesher (surface/mesher.h); when it answers true Build returns CANCELLED and
  // `frame` is not to be used.
  Status Build(const State& state, Frame* frame, const CancelFn& cancelled = nullptr);

 private:
  OutputSettings output_;
  int object_count_;
  // Per object: the index of its material among the scene's distinct material names in
  // object order (the MATERIAL attribute; the export manifest's `materials`).
  std::vector<std::uint16_t> object_material_;
  std::unique_ptr<Mesher> mesher_;  // null without meshing
  std::vector<ColliderSurface> colliders_;  // per collider with output_mesh, in scene order
};

}  // namespace mpm
