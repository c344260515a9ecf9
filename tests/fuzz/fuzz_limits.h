// Limits the fuzz targets load meshes under: small, so that one input stays fast (milliseconds)
// and a large declared or imported mesh is refused instead of processed.
#pragma once

#include "geometry/mesh_loader.h"

namespace mpm::fuzz {

inline MeshLoadLimits SmallMeshLimits() {
  MeshLoadLimits limits;
  limits.max_vertices = 4096;
  limits.max_triangles = 4096;
  limits.max_bytes = 1 << 20;
  return limits;
}

}  // namespace mpm::fuzz
