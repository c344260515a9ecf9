#include "run/frame_builder.h"

#include <algorithm>
#include <string>

#include "surface/collider_surface.h"
#include "surface/mesher.h"

namespace mpm {

FrameBuilder::FrameBuilder(const SceneSetup& scene)
    : output_(scene.output), object_count_(static_cast<int>(scene.object_names.size())) {
  std::vector<std::string> distinct;
  for (int o = 0; o < object_count_; ++o) {
    const std::string name = o < static_cast<int>(scene.object_materials.size()) ? scene.object_materials[o] : "";
    auto it = std::find(distinct.begin(), distinct.end(), name);
    object_material_.push_back(static_cast<std::uint16_t>(it - distinct.begin()));
    if (it == distinct.end()) distinct.push_back(name);
  }
  if (output_.meshing) {
    MesherOptions options;
    options.resolution = output_.mesh_resolution;
    options.kernel = output_.kernel == OutputSettings::Kernel::kSeed          ? SurfaceKernel::kSeed
                     : output_.kernel == OutputSettings::Kernel::kAnisotropic ? SurfaceKernel::kAnisotropic
                                                                              : SurfaceKernel::kParticles;
    options.radius = output_.surface_radius;
    options.iso = output_.surface_iso;
    options.iso_level = output_.iso_level;
    options.smoothing_iterations = output_.mesh_smoothing;
    options.group_spacing = GroupSpacing(scene.state.particles.vol0, scene.state.particles.object,
                                         object_count_);
    mesher_ = std::make_unique<Mesher>(scene.model.Extent(), options);
  }
  const Vec3d extent = scene.model.Extent().cast<double>();
  for (std::size_t c = 0; c < scene.model.colliders.size(); ++c) {
    if (c >= scene.collider_output.size() || !scene.collider_output[c]) continue;
    const Collider& collider = scene.model.colliders[c];
    SurfaceMesh rest;
    if (collider.shape == ColliderShape::kMesh && c < scene.collider_meshes.size())
      rest = MeshSurface(scene.collider_meshes[c].vertices, scene.collider_meshes[c].triangles);
    colliders_.emplace_back(collider, extent, std::move(rest));
  }
}

FrameBuilder::~FrameBuilder() = default;

Status FrameBuilder::Build(const State& state, Frame* frame, const CancelFn& cancelled) {
  const Particles& p = state.particles;
  const std::size_t n = p.size();
  frame->index = state.frame;
  frame->time = state.time;
  frame->substeps = state.substep;
  // Row id[i] of the frame is particle i of the (block-sorted) state.
  frame->positions.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) frame->positions[3 * p.id[i] + a] = static_cast<float>(p.x[i][a]);
  frame->velocities.clear();
  if (output_.velocity) {
    frame->velocities.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a)
        frame->velocities[3 * p.id[i] + a] = static_cast<float>(p.v[i][a]);
  }
  frame->material.clear();
  if (output_.material) {
    frame->material.resize(n);
    for (std::size_t i = 0; i < n; ++i) frame->material[p.id[i]] = object_material_[p.object[i]];
  }
  frame->object.clear();
  if (output_.object) {
    frame->object.resize(n);
    for (std::size_t i = 0; i < n; ++i) frame->object[p.id[i]] = p.object[i];
  }
  frame->meshes.clear();
  if (mesher_)
    if (Status s = mesher_->BuildGroups(p.x, p.object, object_count_, &frame->meshes, cancelled);
        !s.ok())
      return s;
  frame->collider_meshes.resize(colliders_.size());
  for (std::size_t c = 0; c < colliders_.size(); ++c) colliders_[c].At(state.time, &frame->collider_meshes[c]);
  frame->ComputeChecksums();
  return Status::Ok();
}

}  // namespace mpm
