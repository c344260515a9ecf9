// Writes frames as files a person can open, plus manifest.json: per frame one binary PLY of
// the particles (frame_0042_particles.ply: x y z [vx vy vz] [material] [object], in the
// scene's particle order), one mesh per object (frame_0042_bunny.obj / .ply / .glb) and one
// per collider whose surface the frames carry (frame_0042_floor.obj, same format).
// Shared by `mpmctl run` and `mpmctl frames`, so both write identical files.
//
// Resuming: Open reads an existing manifest of the same scene; HasFrame tells which frames
// are already on disk intact (sizes and CRC-32 match), so a rerun fetches only the rest.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "base/status.h"
#include "export/manifest.h"
#include "export/mesh_export.h"
#include "frame/frame.h"

namespace mpm {

struct ExportSettings {
  std::filesystem::path dir;
  bool particles = true;  // frame_0042_particles.ply
  bool meshes = true;     // one mesh file per object
  bool colliders = true;  // one mesh file per collider of the manifest
  MeshFormat mesh_format = MeshFormat::kObj;
};

// The manifest of a run before any frame: scene name, frame_duration (s), frame_count, the
// objects and their distinct materials in order of first use (a material's type is that of
// the first object using it), and the colliders whose surfaces the frames carry
// (Frame::collider_meshes, in that order).
ExportManifest RunManifest(const std::string& scene, double frame_duration, std::int64_t frame_count,
                           std::vector<ManifestObject> objects,
                           std::vector<ManifestCollider> colliders = {});

class FrameExporter {
 public:
  // `base` describes the run (scene, frame_duration, frame_count, objects, materials,
  // colliders; no frames). An existing manifest in dir for another scene, frame count, objects
  // or colliders: FAILED_PRECONDITION.
  Status Open(const ExportSettings& settings, const ExportManifest& base);

  // Whether frame `index` is already on disk with every file it needs intact.
  bool HasFrame(std::int64_t index) const;

  // Writes the frame's files, then the manifest (both atomically).
  Status Write(const Frame& frame);

  const ExportManifest& manifest() const { return manifest_; }
  std::filesystem::path manifest_path() const { return settings_.dir / "manifest.json"; }

 private:
  ExportSettings settings_;
  ExportManifest manifest_;
};

}  // namespace mpm
