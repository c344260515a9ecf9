#include "session/frame_file.h"

#include "session/blob.h"

namespace mpm {
namespace {
constexpr std::string_view kMagic = "MPMFRAME";
constexpr std::uint32_t kVersion = 1;
}  // namespace

std::string EncodeFrameFile(const Frame& frame) {
  BlobWriter w(kMagic, kVersion);
  w.Put(frame.index);
  w.Put(frame.time);
  w.Put(frame.substeps);
  w.PutArray(frame.positions);
  w.PutArray(frame.velocities);
  w.PutArray(frame.material);
  w.PutArray(frame.object);
  w.Put<std::uint64_t>(frame.meshes.size());
  for (const SurfaceMesh& m : frame.meshes) {
    w.PutArray(m.vertices);
    w.PutArray(m.normals);
    w.PutArray(m.triangles);
  }
  return w.Finish();
}

Status DecodeFrameFile(std::string bytes, const std::string& name, Frame* frame) {
  BlobReader r;
  if (Status s = r.Open(std::move(bytes), kMagic, kVersion, name); !s.ok()) return s;
  *frame = Frame{};
  std::uint64_t meshes = 0;
  bool ok = r.Get(&frame->index) && r.Get(&frame->time) && r.Get(&frame->substeps) &&
            r.GetArray(&frame->positions) && r.GetArray(&frame->velocities) &&
            r.GetArray(&frame->material) && r.GetArray(&frame->object) && r.Get(&meshes) &&
            meshes < (1u << 16);
  if (ok) frame->meshes.resize(meshes);
  for (std::size_t i = 0; ok && i < meshes; ++i) {
    SurfaceMesh& m = frame->meshes[i];
    ok = r.GetArray(&m.vertices) && r.GetArray(&m.normals) && r.GetArray(&m.triangles);
  }
  return r.Done(ok);
}

}  // namespace mpm
