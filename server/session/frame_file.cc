#include "session/frame_file.h"

#include "session/blob.h"

namespace mpm {
namespace {
constexpr std::string_view kMagic = "MPMFRAME";
constexpr std::uint32_t kVersion = 1;

void PutMeshes(const std::vector<SurfaceMesh>& meshes, BlobWriter* w) {
  w->Put<std::uint64_t>(meshes.size());
  for (const SurfaceMesh& m : meshes) {
    w->PutArray(m.vertices);
    w->PutArray(m.normals);
    w->PutArray(m.triangles);
  }
}

bool GetMeshes(BlobReader* r, std::vector<SurfaceMesh>* meshes) {
  std::uint64_t n = 0;
  if (!r->Get(&n) || n >= (1u << 16)) return false;
  meshes->resize(n);
  for (SurfaceMesh& m : *meshes)
    if (!r->GetArray(&m.vertices) || !r->GetArray(&m.normals) || !r->GetArray(&m.triangles)) return false;
  return true;
}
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
  PutMeshes(frame.meshes, &w);
  // Appended to version 1: files written before colliders end with the meshes.
  PutMeshes(frame.collider_meshes, &w);
  return w.Finish();
}

Status DecodeFrameFile(std::string bytes, const std::string& name, Frame* frame) {
  BlobReader r;
  if (Status s = r.Open(std::move(bytes), kMagic, kVersion, name); !s.ok()) return s;
  *frame = Frame{};
  bool ok = r.Get(&frame->index) && r.Get(&frame->time) && r.Get(&frame->substeps) &&
            r.GetArray(&frame->positions) && r.GetArray(&frame->velocities) &&
            r.GetArray(&frame->material) && r.GetArray(&frame->object) && GetMeshes(&r, &frame->meshes);
  if (ok && !r.AtEnd()) ok = GetMeshes(&r, &frame->collider_meshes);
  return r.Done(ok);
}

}  // namespace mpm
