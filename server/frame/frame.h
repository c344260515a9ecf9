// One produced frame as the session layer keeps it: particle data in the scene's original
// particle order (Particles::id), so row p is the same particle in every frame, plus one
// surface mesh per object and the surface of each collider shown in frames. Immutable once published (shared as shared_ptr<const Frame>).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "surface/surface_mesh.h"

namespace mpm {

struct Frame {
  std::int64_t index = 0;  // 0 = initial state
  double time = 0;         // sim seconds
  std::int64_t substeps = 0;  // substeps completed since the start, at this frame
  std::vector<float> positions;            // N x 3, scene units
  std::vector<float> velocities;           // N x 3 units/s, or empty (not stored)
  std::vector<std::uint16_t> material;     // N, or empty
  std::vector<std::uint16_t> object;       // N, or empty
  std::vector<SurfaceMesh> meshes;         // one per object, or empty (no meshing)
  // The surface of each collider whose output_mesh is set, in scene order, at `time` (world
  // coordinates, m; surface/collider_surface.h); empty without such colliders.
  std::vector<SurfaceMesh> collider_meshes;

  // CRC-32 (zlib) of each array's bytes, computed once when the frame is built so that every
  // subscriber's FrameEnd checksum is a crc32_combine of these instead of a pass over the
  // data. Valid when `checksummed` (ComputeChecksums, FrameBuilder calls it).
  struct Checksums {
    std::uint32_t positions = 0, velocities = 0, material = 0, object = 0;
    std::vector<std::array<std::uint32_t, 3>> meshes;  // vertices, normals, triangles
    std::vector<std::array<std::uint32_t, 3>> collider_meshes;  // the same per collider mesh
  };
  Checksums checksums;
  bool checksummed = false;

  std::int64_t particle_count() const { return static_cast<std::int64_t>(positions.size() / 3); }
  // Bytes held by the arrays (what the frame store's budget counts).
  std::size_t Bytes() const;
  // Fills `checksums` from the arrays and sets `checksummed`.
  void ComputeChecksums();
};

}  // namespace mpm
