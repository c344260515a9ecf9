#include "wire/frame_proto.h"

namespace mpm {

void ToProto(const FrameHeader& header, v1::FrameHeader* out) {
  out->Clear();
  out->set_index(header.index);
  out->set_time(header.time);
  out->set_particle_count(header.particle_count);
  out->set_position_encoding(header.encoding == PositionEncoding::kUint16 ? v1::UINT16 : v1::FLOAT32);
  if (header.encoding == PositionEncoding::kUint16) {
    v1::Vec3* scale = out->mutable_quantization_scale();
    scale->set_x(header.quantization_scale.x());
    scale->set_y(header.quantization_scale.y());
    scale->set_z(header.quantization_scale.z());
  }
  for (const SectionLayout& s : header.sections) {
    v1::Section* section = out->add_sections();
    section->set_kind(static_cast<v1::Section::Kind>(s.kind));
    section->set_dtype(static_cast<v1::Section::DType>(s.dtype));
    section->set_offset(s.offset);
    section->set_length(s.length);
    section->set_count(s.count);
    section->set_components(s.components);
    section->set_object(s.object);
  }
  out->set_total_bytes(header.total_bytes);
  for (const std::string& name : header.object_names) out->add_object_names(name);
  for (const std::string& material : header.object_materials) out->add_object_materials(material);
  for (const std::string& name : header.collider_names) out->add_collider_names(name);
}

void FromProto(const v1::FrameHeader& header, FrameHeader* out) {
  out->index = header.index();
  out->time = header.time();
  out->particle_count = header.particle_count();
  out->encoding = header.position_encoding() == v1::UINT16 ? PositionEncoding::kUint16 : PositionEncoding::kFloat32;
  const v1::Vec3& scale = header.quantization_scale();  // zeros when unset
  out->quantization_scale = Eigen::Vector3d(scale.x(), scale.y(), scale.z());
  out->sections.clear();
  for (const v1::Section& s : header.sections())
    out->sections.push_back({static_cast<SectionKind>(s.kind()), static_cast<DType>(s.dtype()), s.offset(),
                             s.length(), s.count(), s.components(), s.object()});
  out->total_bytes = header.total_bytes();
  out->object_names.assign(header.object_names().begin(), header.object_names().end());
  out->object_materials.assign(header.object_materials().begin(), header.object_materials().end());
  out->collider_names.assign(header.collider_names().begin(), header.collider_names().end());
}

void ToProto(const FrameEnd& end, v1::FrameEnd* out) {
  out->set_index(end.index);
  out->set_crc32(end.crc32);
  out->set_total_bytes(end.total_bytes);
}

void FromProto(const v1::FrameEnd& end, FrameEnd* out) {
  *out = {end.index(), end.crc32(), end.total_bytes()};
}

Status AddChunk(const v1::FrameChunk& chunk, FrameAssembler* assembler, Frame* frame, bool* done) {
  *done = false;
  switch (chunk.chunk_case()) {
    case v1::FrameChunk::kHeader: {
      FrameHeader header;
      FromProto(chunk.header(), &header);
      return assembler->Begin(header);
    }
    case v1::FrameChunk::kData:
      return assembler->Append(chunk.data());
    case v1::FrameChunk::kEnd: {
      FrameEnd end;
      FromProto(chunk.end(), &end);
      const Status s = assembler->End(end, frame);
      *done = s.ok();
      return s;
    }
    default:
      return InternalError("empty frame chunk");
  }
}

}  // namespace mpm
