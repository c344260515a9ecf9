#include "wire/frame_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <span>

#include <zlib.h>

#include "base/checksum.h"

namespace mpm {
namespace {

// Adds a section of `count` rows x `components` whose bytes are `data` (already in wire
// layout), or, with data null, quantised `positions`.
void Add(SectionKind kind, DType dtype, std::uint64_t count, std::uint32_t components,
         std::int32_t object, const void* data, EncodedFrame* out, FramePieces* pieces,
         const std::uint32_t* crc = nullptr) {
  FrameHeader& h = out->header;
  SectionLayout s{kind, dtype};
  s.offset = h.total_bytes;
  s.length = count * components * DTypeSize(dtype);
  s.count = count;
  s.components = components;
  s.object = object;
  h.sections.push_back(s);
  h.total_bytes += s.length;
  if (s.length == 0) return;
  FramePiece p;
  p.offset = s.offset;
  p.length = s.length;
  p.data = static_cast<const char*>(data);
  if (crc) {
    p.crc32 = *crc;
    p.has_crc32 = true;
  }
  pieces->push_back(p);
}

// q = round(x / extent * 65535), clamped to [0, 65535]. In double: a float32 product is off
// by up to 0.002 of a step near 65535, enough to round the wrong way and break the promised
// error bound (extent / 131070).
inline std::uint16_t Quantize(float x, double inverse_scale) {
  const double u = double(x) * inverse_scale;
  if (!(u > 0)) return 0;  // NaN too
  if (u >= 65535) return 65535;
  return static_cast<std::uint16_t>(u + 0.5);
}

// Bytes [begin, end) of a quantised positions piece (offsets relative to the piece).
void CopyQuantized(const FramePiece& p, std::uint64_t begin, std::uint64_t end, char* dst) {
  std::uint64_t b = begin;
  // A leading odd byte (only with odd chunk sizes): the high byte of element b / 2.
  if (b % 2 && b < end) {
    const std::uint64_t i = b / 2;
    const std::uint16_t q = Quantize(p.positions[i], p.inverse_scale[i % 3]);
    std::memcpy(dst, reinterpret_cast<const char*>(&q) + 1, 1);
    ++dst;
    ++b;
  }
  std::uint64_t i = b / 2;
  const std::uint64_t whole_end = b + (end - b) / 2 * 2;
  const std::uint64_t i_end = whole_end / 2;
  auto* q = reinterpret_cast<unsigned char*>(dst);
  const auto one = [&] {
    const std::uint16_t v = Quantize(p.positions[i], p.inverse_scale[i % 3]);
    std::memcpy(q, &v, 2);
    ++i;
    q += 2;
  };
  while (i < i_end && i % 3) one();
  // Whole particles, a block at a time through a small buffer, in a branch-free loop over
  // contiguous values that the compiler vectorises (scales repeat x, y, z).
  constexpr std::size_t kBlock = 3 * 256;
  double scale[kBlock];
  for (std::size_t k = 0; k < kBlock; ++k) scale[k] = p.inverse_scale[k % 3];
  std::uint16_t block[kBlock];
  while (i + 3 <= i_end) {
    const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>((i_end - i) / 3 * 3, kBlock));
    const float* x = p.positions + i;
    for (std::size_t k = 0; k < m; ++k) {
      // max(0, NaN) = 0; u + 0.5 rounds half up for u >= 0.
      const double u = std::min(std::max(0.0, double(x[k]) * scale[k]), 65535.0);
      block[k] = static_cast<std::uint16_t>(static_cast<int>(u + 0.5));
    }
    std::memcpy(q, block, 2 * m);
    q += 2 * m;
    i += m;
  }
  while (i < i_end) one();
  if (whole_end < end) {  // a trailing odd byte: the low byte of element i
    const std::uint16_t v = Quantize(p.positions[i], p.inverse_scale[i % 3]);
    std::memcpy(q, &v, 1);
  }
}

}  // namespace

Status PlanFrame(const Frame& frame, const FrameContentSpec& spec, const Eigen::Vector3d& extent,
                 EncodedFrame* out, FramePieces* pieces) {
  static_assert(std::endian::native == std::endian::little, "wire layout is little-endian");
  if (spec.velocity && frame.velocities.empty() && frame.particle_count() > 0)
    return InvalidArgumentError(
        "content.attributes: VELOCITY is not stored by this session (scene output.attributes)");
  if (spec.material && frame.material.empty() && frame.particle_count() > 0)
    return InvalidArgumentError(
        "content.attributes: MATERIAL is not stored by this session (scene output.attributes)");
  if (spec.object && frame.object.empty() && frame.particle_count() > 0)
    return InvalidArgumentError(
        "content.attributes: OBJECT is not stored by this session (scene output.attributes)");
  if (spec.meshes && frame.meshes.empty())
    return InvalidArgumentError(
        "content.meshes: this session does not build meshes (scene output.meshing)");
  if (!spec.particles && (spec.velocity || spec.material || spec.object))
    return InvalidArgumentError("content.attributes: attributes need content.particles");

  FrameHeader& h = out->header;
  h.index = frame.index;
  h.time = frame.time;
  h.particle_count = frame.particle_count();
  h.encoding = spec.encoding;
  h.quantization_scale.setZero();
  h.sections.clear();
  h.total_bytes = 0;
  h.object_names.clear();
  h.object_materials.clear();
  h.collider_names.clear();
  out->bytes.clear();
  out->crc32 = 0;
  pieces->clear();
  const std::uint64_t n = frame.particle_count();
  const Frame::Checksums* c = frame.checksummed ? &frame.checksums : nullptr;
  const auto crc = [&](const std::uint32_t& v) { return c ? &v : nullptr; };
  if (spec.particles) {
    if (spec.encoding == PositionEncoding::kUint16) {
      Add(SectionKind::kPositions, DType::kUint16, n, 3, -1, nullptr, out, pieces);
      if (!pieces->empty()) {
        FramePiece& p = pieces->back();
        p.positions = frame.positions.data();
        for (int a = 0; a < 3; ++a) p.inverse_scale[a] = 65535.0 / extent[a];
      }
      h.quantization_scale = extent / 65535.0;
    } else {
      Add(SectionKind::kPositions, DType::kFloat32, n, 3, -1, frame.positions.data(), out, pieces,
          crc(frame.checksums.positions));
    }
    if (spec.velocity)
      Add(SectionKind::kVelocities, DType::kFloat32, n, 3, -1, frame.velocities.data(), out, pieces,
          crc(frame.checksums.velocities));
    if (spec.material)
      Add(SectionKind::kMaterial, DType::kUint16, n, 1, -1, frame.material.data(), out, pieces,
          crc(frame.checksums.material));
    if (spec.object)
      Add(SectionKind::kObject, DType::kUint16, n, 1, -1, frame.object.data(), out, pieces,
          crc(frame.checksums.object));
  }
  // Vertices, normals and triangles of each mesh of a group, from `first` on.
  const auto add_meshes = [&](const std::vector<SurfaceMesh>& meshes,
                              const std::vector<std::array<std::uint32_t, 3>>* crcs, SectionKind first) {
    const auto kind = [&](int k) { return static_cast<SectionKind>(static_cast<int>(first) + k); };
    for (std::size_t o = 0; o < meshes.size(); ++o) {
      const SurfaceMesh& m = meshes[o];
      const auto obj = static_cast<std::int32_t>(o);
      const std::array<std::uint32_t, 3>* known = crcs && o < crcs->size() ? &(*crcs)[o] : nullptr;
      Add(kind(0), DType::kFloat32, m.vertices.size(), 3, obj, m.vertices.data(), out, pieces,
          known ? &(*known)[0] : nullptr);
      Add(kind(1), DType::kFloat32, m.normals.size(), 3, obj, m.normals.data(), out, pieces,
          known ? &(*known)[1] : nullptr);
      Add(kind(2), DType::kUint32, m.triangles.size(), 3, obj, m.triangles.data(), out, pieces,
          known ? &(*known)[2] : nullptr);
    }
  };
  if (spec.meshes) add_meshes(frame.meshes, c ? &c->meshes : nullptr, SectionKind::kMeshVertices);
  if (spec.colliders)
    add_meshes(frame.collider_meshes, c ? &c->collider_meshes : nullptr, SectionKind::kColliderVertices);
  // The whole checksum from the pieces' own, when each has one.
  out->crc32_known = std::all_of(pieces->begin(), pieces->end(), [](const FramePiece& p) { return p.has_crc32; });
  if (out->crc32_known)
    for (const FramePiece& p : *pieces)
      out->crc32 = static_cast<std::uint32_t>(crc32_combine(out->crc32, p.crc32, static_cast<z_off_t>(p.length)));
  return Status::Ok();
}

void CopyFrameBytes(const FramePieces& pieces, std::uint64_t offset, std::size_t n, char* dst) {
  const std::uint64_t end = offset + n;
  // The first piece that ends after `offset` (pieces are in offset order).
  auto it = std::upper_bound(pieces.begin(), pieces.end(), offset, [](std::uint64_t off, const FramePiece& p) {
    return off < p.offset + p.length;
  });
  for (; it != pieces.end() && it->offset < end; ++it) {
    const std::uint64_t b = std::max(offset, it->offset), e = std::min(end, it->offset + it->length);
    char* out = dst + (b - offset);
    if (it->data)
      std::memcpy(out, it->data + (b - it->offset), e - b);
    else
      CopyQuantized(*it, b - it->offset, e - it->offset, out);
  }
}

Status EncodeFrame(const Frame& frame, const FrameContentSpec& spec,
                   const Eigen::Vector3d& extent, EncodedFrame* out) {
  FramePieces pieces;
  if (Status s = PlanFrame(frame, spec, extent, out, &pieces); !s.ok()) return s;
  out->bytes.resize(out->header.total_bytes);
  CopyFrameBytes(pieces, 0, out->bytes.size(), out->bytes.data());
  out->crc32 = Crc32(0, std::as_bytes(std::span(out->bytes.data(), out->bytes.size())));
  out->crc32_known = true;
  return Status::Ok();
}

namespace {

// Copies section `s` of `data` (within it: DecodeFrame checks) into *out as T values (whole
// ones: a length that is no multiple of sizeof(T) loses its tail instead of overrunning).
template <typename T>
void CopySection(const SectionLayout& s, std::string_view data, std::vector<T>* out) {
  out->resize(s.length / sizeof(T));
  if (!out->empty())
    std::memcpy(static_cast<void*>(out->data()), data.data() + s.offset, out->size() * sizeof(T));
}

// Copies mesh section `s` (of a group whose vertices' kind is `first`: then normals, then
// triangles) into mesh s.object of `count` *meshes; false for an index outside them.
bool CopyMeshSection(const SectionLayout& s, std::string_view data, SectionKind first, std::size_t count,
                     std::vector<SurfaceMesh>* meshes) {
  if (s.object < 0 || static_cast<std::size_t>(s.object) >= count) return false;
  if (meshes->size() < count) meshes->resize(count);
  SurfaceMesh& m = (*meshes)[s.object];
  const int k = static_cast<int>(s.kind) - static_cast<int>(first);
  if (k == 0) CopySection(s, data, &m.vertices);
  else if (k == 1) CopySection(s, data, &m.normals);
  else CopySection(s, data, &m.triangles);
  return true;
}

}  // namespace

Status DecodeFrame(const FrameHeader& header, std::string_view data, Frame* frame) {
  *frame = Frame{};
  frame->index = header.index;
  frame->time = header.time;
  const std::size_t objects = header.object_names.size();
  const std::size_t colliders = header.collider_names.size();
  for (const SectionLayout& s : header.sections) {
    if (s.offset > data.size() || s.length > data.size() - s.offset)  // no overflow of the sum
      return FrameDataLoss(header, "section past the data");
    switch (s.kind) {
      case SectionKind::kPositions:
        if (s.dtype == DType::kUint16) {
          std::vector<std::uint16_t> q;
          CopySection(s, data, &q);
          frame->positions.resize(q.size());
          for (std::size_t i = 0; i < q.size(); ++i)
            frame->positions[i] = DequantizeCoordinate(q[i], header.quantization_scale[i % 3]);
        } else {
          CopySection(s, data, &frame->positions);
        }
        break;
      case SectionKind::kVelocities: CopySection(s, data, &frame->velocities); break;
      case SectionKind::kMaterial: CopySection(s, data, &frame->material); break;
      case SectionKind::kObject: CopySection(s, data, &frame->object); break;
      case SectionKind::kMeshVertices:
      case SectionKind::kMeshNormals:
      case SectionKind::kMeshTriangles:
        if (!CopyMeshSection(s, data, SectionKind::kMeshVertices, objects, &frame->meshes))
          return FrameDataLoss(header, "mesh section of unknown object " + std::to_string(s.object));
        break;
      case SectionKind::kColliderVertices:
      case SectionKind::kColliderNormals:
      case SectionKind::kColliderTriangles:
        if (!CopyMeshSection(s, data, SectionKind::kColliderVertices, colliders, &frame->collider_meshes))
          return FrameDataLoss(header, "collider section of unknown collider " + std::to_string(s.object));
        break;
      default:
        break;  // a newer daemon's section: skip
    }
  }
  return Status::Ok();
}

}  // namespace mpm
