// Fuzz target: mesh bytes as a scene embeds them, through LoadMeshBytes (assimp behind it) under
// small limits. Input: byte 0 picks the format hint (mesh_formats.h), the rest is the mesh.
// MESH_FUZZ_FORMAT=ply (any hint) fixes the hint instead, to fuzz one importer at a time.
// A load that succeeds gives what mesh_loader.h promises: triangles over finite vertices.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz/fuzz_check.h"
#include "fuzz/fuzz_limits.h"
#include "fuzz/mesh_formats.h"
#include "geometry/mesh_loader.h"

namespace {
const char* fixed_format = nullptr;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fixed_format = std::getenv("MESH_FUZZ_FORMAT");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mpm;
  if (size < 1) return 0;
  const std::string format = fixed_format != nullptr
                                 ? fixed_format
                                 : std::string(fuzz::kMeshFormats[data[0] % fuzz::kMeshFormats.size()]);
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  TriMesh mesh;
  std::vector<std::string> warnings;
  if (!LoadMeshBytes(bytes, format, fuzz::SmallMeshLimits(), &mesh, &warnings).ok()) {
    FUZZ_CHECK(mesh.vertices.empty() && mesh.triangles.empty());
    return 0;
  }
  FUZZ_CHECK(!mesh.triangles.empty());
  for (const Vec3d& v : mesh.vertices) FUZZ_CHECK(v.allFinite());
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) FUZZ_CHECK(t(c) >= 0 && std::size_t(t(c)) < mesh.vertices.size());
  return 0;
}
