// Frame <-> the wire's byte layout (proto/mpm/v1/simulation.proto, FrameHeader and Section),
// both directions, without proto types (wire/frame_proto.h converts the header).
//
// The data is the concatenation of sections, little-endian, in this order: POSITIONS
// (N x 3 float32, or uint16 quantised over [0, extent]), VELOCITIES (N x 3 float32),
// MATERIAL (N uint16), OBJECT (N uint16), then per object o: MESH_VERTICES (V x 3 float32),
// MESH_NORMALS (V x 3 float32), MESH_TRIANGLES (T x 3 uint32), then the same per collider
// surface c (COLLIDER_VERTICES, COLLIDER_NORMALS, COLLIDER_TRIANGLES with object = c). Sections
// not asked for are absent. The checksum is zlib's CRC-32 of all data bytes.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "base/status.h"
#include "frame/frame.h"
#include "wire/frame_header.h"

namespace mpm {

// What a client asked for (FrameContent).
struct FrameContentSpec {
  bool particles = true;
  bool velocity = false, material = false, object = false;
  bool meshes = false;
  bool colliders = false;  // the frame's collider surfaces, however many (none is no error)
  PositionEncoding encoding = PositionEncoding::kFloat32;
};

// A frame in wire layout: its header, its data and the data's CRC-32 (FrameEnd's).
struct EncodedFrame {
  FrameHeader header;       // object names and materials empty: the caller's to fill
  std::string bytes;        // header.total_bytes bytes; empty from PlanFrame
  std::uint32_t crc32 = 0;  // of the data bytes (see crc32_known)
  // EncodeFrame: always. PlanFrame: when the frame is checksummed and nothing is quantised
  // (the checksum then combines the frame's per-array ones); otherwise compute it over the
  // bytes CopyFrameBytes produces.
  bool crc32_known = false;
};

// Where the bytes of a planned frame come from: runs of the frame's own arrays (already in
// wire layout) or positions to quantise. Points into the Frame, which must outlive it.
struct FramePiece {
  std::uint64_t offset = 0, length = 0;  // bytes of the frame's data
  const char* data = nullptr;            // raw bytes, or null: quantise `positions`
  const float* positions = nullptr;      // N x 3 (uint16 positions)
  double inverse_scale[3] = {0, 0, 0};   // 65535 / extent
  std::uint32_t crc32 = 0;               // of the raw bytes, when has_crc32
  bool has_crc32 = false;
};
using FramePieces = std::vector<FramePiece>;

// Encodes `frame` as `spec` asks. `extent` is the domain size (uint16 quantisation). Asking
// for an attribute or meshes the frame does not hold: INVALID_ARGUMENT naming the field.
// `out` is reused (its buffer keeps its capacity).
Status EncodeFrame(const Frame& frame, const FrameContentSpec& spec,
                   const Eigen::Vector3d& extent, EncodedFrame* out);

// EncodeFrame without the bytes: the same checks, header fields and sections (bytes empty,
// crc32 as crc32_known says), and `pieces` to produce the bytes with CopyFrameBytes in any
// number of runs.
// This is how StreamFrames sends a frame chunk by chunk straight from the frame's arrays.
Status PlanFrame(const Frame& frame, const FrameContentSpec& spec, const Eigen::Vector3d& extent,
                 EncodedFrame* out, FramePieces* pieces);

// Writes bytes [offset, offset + n) of a planned frame's data to `dst`
// (offset + n <= header.total_bytes).
void CopyFrameBytes(const FramePieces& pieces, std::uint64_t offset, std::size_t n, char* dst);

// Inverse of the uint16 quantisation of one coordinate, for tests and clients.
inline float DequantizeCoordinate(std::uint16_t q, double scale) {
  return static_cast<float>(q * scale);
}

// Unpacks a frame's data (verified: wire/frame_assembler.h checks size and CRC-32) as `header`
// describes it into *frame (replaced): index, time, the particle arrays present, uint16
// positions dequantised (DequantizeCoordinate), and one mesh per object (header.object_names)
// when mesh sections are present, and one collider surface per header.collider_names when
// collider sections are. Sections of kinds not listed in SectionKind are skipped.
// DATA_LOSS for a section past the end of `data`, a mesh section of an unknown object or a
// collider section of an unknown collider.
Status DecodeFrame(const FrameHeader& header, std::string_view data, Frame* frame);

}  // namespace mpm
