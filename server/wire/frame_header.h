// What travels in front of and behind a frame's data on the wire, as plain structs: the header
// (FrameHeader: which sections the data holds, where, in what type) and the end marker
// (FrameEnd: size and CRC-32). They mirror mpm.v1.FrameHeader, Section and FrameEnd of
// proto/mpm/v1/simulation.proto field for field; wire/frame_proto.h is the one conversion.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/status.h"

namespace mpm {

// Values match PositionEncoding in simulation.proto.
enum class PositionEncoding { kFloat32 = 1, kUint16 = 2 };

// Values match Section.Kind and Section.DType in simulation.proto. A newer daemon may send
// kinds not listed here; decoders skip them.
enum class SectionKind {
  kPositions = 1, kVelocities = 2, kMaterial = 3, kObject = 4,
  kMeshVertices = 5, kMeshNormals = 6, kMeshTriangles = 7,
  kColliderVertices = 8, kColliderNormals = 9, kColliderTriangles = 10,
};
enum class DType { kFloat32 = 1, kUint16 = 2, kUint32 = 3 };

// Bytes of one value: 2 for kUint16, 4 otherwise.
constexpr std::size_t DTypeSize(DType t) { return t == DType::kUint16 ? 2 : 4; }

// One section of a frame's data: `count` rows of `components` values of `dtype`.
struct SectionLayout {
  SectionKind kind;
  DType dtype;
  std::uint64_t offset = 0, length = 0;  // bytes; length = count * components * DTypeSize
  std::uint64_t count = 0;               // rows: particles, vertices or triangles
  std::uint32_t components = 1;          // 3 or 1
  std::int32_t object = -1;              // mesh sections: object index; collider sections:
                                         // collider index (collider_names); -1 otherwise

  bool operator==(const SectionLayout&) const = default;
};

struct FrameHeader {
  std::int64_t index = 0;  // frame number, 0 = the initial state
  double time = 0;         // sim seconds
  std::int64_t particle_count = 0;
  PositionEncoding encoding = PositionEncoding::kFloat32;
  Eigen::Vector3d quantization_scale = Eigen::Vector3d::Zero();  // uint16: x = q * scale; else 0
  std::vector<SectionLayout> sections;  // in byte order; they tile [0, total_bytes)
  std::uint64_t total_bytes = 0;        // sum of the sections' lengths
  // The session's objects and their material names, in object-id order. Mesh sections index
  // them. The encoder leaves them empty (it sees a Frame only); the service fills them.
  std::vector<std::string> object_names, object_materials;
  // The colliders whose surfaces the frame carries; collider sections index them. Filled by
  // the service as the object names.
  std::vector<std::string> collider_names;

  bool operator==(const FrameHeader&) const = default;
};

// After the data: its size and zlib CRC-32 (base/checksum.h).
struct FrameEnd {
  std::int64_t index = 0;
  std::uint32_t crc32 = 0;
  std::uint64_t total_bytes = 0;

  bool operator==(const FrameEnd&) const = default;
};

// DATA_LOSS "frame <index>: <what>": a frame's bytes do not match its header.
inline Status FrameDataLoss(const FrameHeader& header, const std::string& what) {
  return {StatusCode::kDataLoss, "frame " + std::to_string(header.index) + ": " + what};
}

}  // namespace mpm
