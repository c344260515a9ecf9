#include "frame/frame.h"

#include <span>

#include "base/checksum.h"

namespace mpm {

std::size_t Frame::Bytes() const {
  std::size_t n = sizeof(Frame) + positions.size() * sizeof(float) +
                  velocities.size() * sizeof(float) +
                  (material.size() + object.size()) * sizeof(std::uint16_t);
  for (const std::vector<SurfaceMesh>* group : {&meshes, &collider_meshes})
    for (const SurfaceMesh& m : *group)
      n += sizeof(SurfaceMesh) + (m.vertices.size() + m.normals.size()) * sizeof(Eigen::Vector3f) +
           m.triangles.size() * sizeof(m.triangles[0]);
  return n;
}

namespace {
template <class T>
std::uint32_t CrcOf(const std::vector<T>& v) {
  return Crc32(0, std::as_bytes(std::span(v.data(), v.size())));
}

// Vertices', normals' and triangles' CRC-32 of each mesh.
std::vector<std::array<std::uint32_t, 3>> MeshCrcs(const std::vector<SurfaceMesh>& meshes) {
  std::vector<std::array<std::uint32_t, 3>> out;
  out.reserve(meshes.size());
  for (const SurfaceMesh& m : meshes) out.push_back({CrcOf(m.vertices), CrcOf(m.normals), CrcOf(m.triangles)});
  return out;
}
}  // namespace

void Frame::ComputeChecksums() {
  checksums.positions = CrcOf(positions);
  checksums.velocities = CrcOf(velocities);
  checksums.material = CrcOf(material);
  checksums.object = CrcOf(object);
  checksums.meshes = MeshCrcs(meshes);
  checksums.collider_meshes = MeshCrcs(collider_meshes);
  checksummed = true;
}

}  // namespace mpm
