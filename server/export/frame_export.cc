#include "export/frame_export.h"

#include "base/checksum.h"
#include "export/export_names.h"
#include "export/particle_ply.h"

namespace mpm {

ExportManifest RunManifest(const std::string& scene, double frame_duration, std::int64_t frame_count,
                           std::vector<ManifestObject> objects,
                           std::vector<ManifestCollider> colliders) {
  ExportManifest m;
  m.scene = scene;
  m.frame_duration = frame_duration;
  m.frame_count = frame_count;
  for (const ManifestObject& o : objects) {
    bool known = false;
    for (const ManifestMaterial& mat : m.materials) known = known || mat.name == o.material;
    if (!known) m.materials.push_back({o.material, o.material_type});
  }
  m.objects = std::move(objects);
  m.colliders = std::move(colliders);
  return m;
}

Status FrameExporter::Open(const ExportSettings& settings, const ExportManifest& base) {
  settings_ = settings;
  manifest_ = base;
  manifest_.frames.clear();
  std::error_code ec;
  std::filesystem::create_directories(settings.dir, ec);
  if (ec) return InvalidArgumentError("--out: cannot create " + settings.dir.string() + ": " + ec.message());
  ExportManifest existing;
  const Status read = ReadManifest(manifest_path(), &existing);
  if (read.code() == StatusCode::kNotFound) return Status::Ok();
  if (!read.ok()) return read;
  if (existing.scene != base.scene || existing.frame_count != base.frame_count ||
      existing.objects != base.objects || existing.colliders != base.colliders)
    return {StatusCode::kFailedPrecondition,
            "--out: " + manifest_path().string() + " belongs to another run (scene \"" + existing.scene +
                "\", " + std::to_string(existing.frame_count) + " frames); use another folder"};
  manifest_.frames = std::move(existing.frames);
  return Status::Ok();
}

bool FrameExporter::HasFrame(std::int64_t index) const {
  const ManifestFrame* f = manifest_.FindFrame(index);
  if (!f) return false;
  bool particles = false;
  std::size_t meshes = 0, colliders = 0;
  for (const ManifestFile& file : f->files) {
    if (file.kind == ManifestFileKind::kParticles) particles = true;
    else if (file.format != MeshFormatName(settings_.mesh_format)) continue;
    else if (file.kind == ManifestFileKind::kCollider) {
      if (!settings_.colliders) continue;
      ++colliders;
    }
    else ++meshes;
    FileDigest digest;
    if (!DigestFile(settings_.dir / file.path, &digest).ok() || digest.bytes != file.bytes ||
        digest.crc32 != file.crc32)
      return false;
  }
  return (!settings_.particles || particles) && (!settings_.meshes || meshes == manifest_.objects.size()) &&
         (!settings_.colliders || colliders == manifest_.colliders.size());
}

Status FrameExporter::Write(const Frame& frame) {
  ManifestFrame entry;
  entry.index = frame.index;
  entry.time = frame.time;
  if (const ManifestFrame* old = manifest_.FindFrame(frame.index))
    for (const ManifestFile& f : old->files) {  // keep files of the other kind or format
      const bool format = f.format == MeshFormatName(settings_.mesh_format);
      const bool rewritten = f.kind == ManifestFileKind::kParticles ? settings_.particles
                             : f.kind == ManifestFileKind::kCollider ? settings_.colliders && format
                                                                     : settings_.meshes && format;
      if (!rewritten) entry.files.push_back(f);
    }
  const std::int64_t count = manifest_.frame_count;
  if (settings_.particles) {
    ManifestFile file;
    file.path = ParticlesFileName(frame.index, count);
    file.kind = ManifestFileKind::kParticles;
    file.format = "ply";
    FileDigest digest;
    const ParticleFrameView view{frame.positions, frame.velocities, frame.material, frame.object};
    if (Status s = WriteParticlePly(settings_.dir / file.path, view, &digest); !s.ok()) return s;
    file.bytes = digest.bytes;
    file.crc32 = digest.crc32;
    entry.files.push_back(file);
  }
  // One mesh file of `kind` named after `name` (its material `material`).
  const auto write_mesh = [&](const SurfaceMesh& mesh, ManifestFileKind kind, const std::string& name,
                              const std::string& material) {
    ManifestFile file;
    file.path = FrameFileName(frame.index, count, name, MeshFormatExtension(settings_.mesh_format));
    file.kind = kind;
    file.object = name;
    file.format = std::string(MeshFormatName(settings_.mesh_format));
    FileDigest digest;
    if (Status s = WriteMesh(mesh, settings_.mesh_format, settings_.dir / file.path, name, material, &digest);
        !s.ok())
      return s;
    file.bytes = digest.bytes;
    file.crc32 = digest.crc32;
    entry.files.push_back(file);
    return Status::Ok();
  };
  if (settings_.meshes)
    for (std::size_t o = 0; o < manifest_.objects.size() && o < frame.meshes.size(); ++o) {
      const ManifestObject& obj = manifest_.objects[o];
      if (Status s = write_mesh(frame.meshes[o], ManifestFileKind::kMesh, obj.name, obj.material); !s.ok())
        return s;
    }
  if (settings_.colliders)
    for (std::size_t c = 0; c < manifest_.colliders.size() && c < frame.collider_meshes.size(); ++c) {
      const ManifestCollider& col = manifest_.colliders[c];
      if (Status s = write_mesh(frame.collider_meshes[c], ManifestFileKind::kCollider, col.name, "collider");
          !s.ok())
        return s;
    }
  if (Status s = manifest_.AddFrame(std::move(entry)); !s.ok()) return s;
  return WriteManifest(manifest_path(), manifest_);
}

}  // namespace mpm
