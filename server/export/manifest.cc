#include "export/manifest.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <system_error>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "base/regular_file.h"

namespace mpm {
namespace {

using Json = nlohmann::ordered_json;

const char* KindName(ManifestFileKind kind) {
  switch (kind) {
    case ManifestFileKind::kParticles: return "particles";
    case ManifestFileKind::kCollider: return "collider";
    case ManifestFileKind::kMesh: break;
  }
  return "mesh";
}

// "string", "array", ..., "number 1.5" for what a field holds instead of what it should.
std::string Describe(const Json& j) {
  if (j.is_number_float()) return "number " + j.dump();
  if (j.is_number_integer()) return "integer " + j.dump();
  return j.type_name();
}

// Reads fields of the manifest's JSON, naming the field path in every error.
class Reader {
 public:
  explicit Reader(std::string_view name) : name_(name) {}

  Status Fail(const std::string& field, const std::string& reason) const {
    return InvalidArgumentError(name_ + ": " + field + ": " + reason);
  }

  // Checks that `j` is an object with exactly the keys `keys`.
  Status Object(const Json& j, const std::string& field,
                std::initializer_list<std::string_view> keys) const {
    const std::string where = field.empty() ? "(top level)" : field;
    if (!j.is_object()) return Fail(where, "expected an object, got " + Describe(j));
    for (std::string_view key : keys) {
      if (!j.contains(key)) return Fail(Join(field, key), "missing");
    }
    for (const auto& [key, value] : j.items()) {
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        return Fail(Join(field, key), "unknown field");
    }
    return Status::Ok();
  }

  static std::string Join(const std::string& field, std::string_view key) {
    return field.empty() ? std::string(key) : field + "." + std::string(key);
  }
  static std::string Index(const std::string& field, std::size_t i) {
    return field + "[" + std::to_string(i) + "]";
  }

  Status String(const Json& j, const std::string& field, std::string* out) const {
    if (!j.is_string()) return Fail(field, "expected a string, got " + Describe(j));
    *out = j.get<std::string>();
    return Status::Ok();
  }
  Status Int64(const Json& j, const std::string& field, std::int64_t* out) const {
    if (j.is_number_unsigned() &&
        j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      *out = static_cast<std::int64_t>(j.get<std::uint64_t>());
      return Status::Ok();
    }
    if (j.is_number_integer() && !j.is_number_unsigned()) {
      *out = j.get<std::int64_t>();
      return Status::Ok();
    }
    return Fail(field, "expected a 64-bit integer, got " + Describe(j));
  }
  Status UInt(const Json& j, const std::string& field, std::uint64_t max, const char* what,
              std::uint64_t* out) const {
    if (!j.is_number_unsigned() || j.get<std::uint64_t>() > max)
      return Fail(field, std::string("expected ") + what + ", got " + Describe(j));
    *out = j.get<std::uint64_t>();
    return Status::Ok();
  }
  Status Double(const Json& j, const std::string& field, double* out) const {
    if (!j.is_number()) return Fail(field, "expected a number, got " + Describe(j));
    *out = j.get<double>();
    return Status::Ok();
  }
  Status Array(const Json& j, const std::string& field) const {
    if (!j.is_array()) return Fail(field, "expected an array, got " + Describe(j));
    return Status::Ok();
  }

 private:
  std::string name_;
};

#define MPM_RETURN_IF_ERROR(expr)    \
  do {                               \
    if (Status s_ = (expr); !s_.ok()) return s_; \
  } while (0)

Status ParseFile(const Reader& r, const Json& j, const std::string& f, ManifestFile* file) {
  MPM_RETURN_IF_ERROR(r.Object(j, f, {"path", "kind", "object", "format", "bytes", "crc32"}));
  MPM_RETURN_IF_ERROR(r.String(j["path"], f + ".path", &file->path));
  std::string kind;
  MPM_RETURN_IF_ERROR(r.String(j["kind"], f + ".kind", &kind));
  if (kind == "mesh") {
    file->kind = ManifestFileKind::kMesh;
  } else if (kind == "particles") {
    file->kind = ManifestFileKind::kParticles;
  } else if (kind == "collider") {
    file->kind = ManifestFileKind::kCollider;
  } else {
    return r.Fail(f + ".kind", "\"" + kind + "\" is not \"mesh\", \"particles\" or \"collider\"");
  }
  MPM_RETURN_IF_ERROR(r.String(j["object"], f + ".object", &file->object));
  MPM_RETURN_IF_ERROR(r.String(j["format"], f + ".format", &file->format));
  MPM_RETURN_IF_ERROR(r.UInt(j["bytes"], f + ".bytes", std::numeric_limits<std::uint64_t>::max(),
                             "an unsigned integer", &file->bytes));
  std::uint64_t crc = 0;
  MPM_RETURN_IF_ERROR(r.UInt(j["crc32"], f + ".crc32", 0xffffffffu, "an unsigned 32-bit integer", &crc));
  file->crc32 = static_cast<std::uint32_t>(crc);
  return Status::Ok();
}

Status ParseFrame(const Reader& r, const Json& j, const std::string& f, ManifestFrame* frame) {
  MPM_RETURN_IF_ERROR(r.Object(j, f, {"index", "time", "files"}));
  MPM_RETURN_IF_ERROR(r.Int64(j["index"], f + ".index", &frame->index));
  MPM_RETURN_IF_ERROR(r.Double(j["time"], f + ".time", &frame->time));
  MPM_RETURN_IF_ERROR(r.Array(j["files"], f + ".files"));
  frame->files.resize(j["files"].size());
  for (std::size_t i = 0; i < frame->files.size(); ++i)
    MPM_RETURN_IF_ERROR(ParseFile(r, j["files"][i], Reader::Index(f + ".files", i), &frame->files[i]));
  return Status::Ok();
}

Status ParseJson(const Reader& r, const Json& j, ExportManifest* m) {
  // "colliders" is optional: manifests without colliders (and those before them) have none.
  const bool colliders = j.is_object() && j.contains("colliders");
  MPM_RETURN_IF_ERROR(colliders ? r.Object(j, "", {"manifest_version", "scene", "frame_duration", "frame_count",
                                                   "materials", "objects", "colliders", "frames"})
                                : r.Object(j, "", {"manifest_version", "scene", "frame_duration",
                                                   "frame_count", "materials", "objects", "frames"}));
  std::int64_t version = 0;
  MPM_RETURN_IF_ERROR(r.Int64(j["manifest_version"], "manifest_version", &version));
  if (version != kManifestVersion) {
    return r.Fail("manifest_version", std::to_string(version) + " is not supported (only " +
                                          std::to_string(kManifestVersion) + ")");
  }
  MPM_RETURN_IF_ERROR(r.String(j["scene"], "scene", &m->scene));
  MPM_RETURN_IF_ERROR(r.Double(j["frame_duration"], "frame_duration", &m->frame_duration));
  MPM_RETURN_IF_ERROR(r.Int64(j["frame_count"], "frame_count", &m->frame_count));

  MPM_RETURN_IF_ERROR(r.Array(j["materials"], "materials"));
  m->materials.resize(j["materials"].size());
  for (std::size_t i = 0; i < m->materials.size(); ++i) {
    const std::string f = Reader::Index("materials", i);
    const Json& e = j["materials"][i];
    MPM_RETURN_IF_ERROR(r.Object(e, f, {"name", "type"}));
    MPM_RETURN_IF_ERROR(r.String(e["name"], f + ".name", &m->materials[i].name));
    MPM_RETURN_IF_ERROR(r.String(e["type"], f + ".type", &m->materials[i].type));
  }
  MPM_RETURN_IF_ERROR(r.Array(j["objects"], "objects"));
  m->objects.resize(j["objects"].size());
  for (std::size_t i = 0; i < m->objects.size(); ++i) {
    const std::string f = Reader::Index("objects", i);
    const Json& e = j["objects"][i];
    MPM_RETURN_IF_ERROR(r.Object(e, f, {"name", "material", "material_type"}));
    MPM_RETURN_IF_ERROR(r.String(e["name"], f + ".name", &m->objects[i].name));
    MPM_RETURN_IF_ERROR(r.String(e["material"], f + ".material", &m->objects[i].material));
    MPM_RETURN_IF_ERROR(
        r.String(e["material_type"], f + ".material_type", &m->objects[i].material_type));
  }
  if (colliders) {
    MPM_RETURN_IF_ERROR(r.Array(j["colliders"], "colliders"));
    m->colliders.resize(j["colliders"].size());
    for (std::size_t i = 0; i < m->colliders.size(); ++i) {
      const std::string f = Reader::Index("colliders", i);
      const Json& e = j["colliders"][i];
      MPM_RETURN_IF_ERROR(r.Object(e, f, {"name", "shape"}));
      MPM_RETURN_IF_ERROR(r.String(e["name"], f + ".name", &m->colliders[i].name));
      MPM_RETURN_IF_ERROR(r.String(e["shape"], f + ".shape", &m->colliders[i].shape));
    }
  }
  MPM_RETURN_IF_ERROR(r.Array(j["frames"], "frames"));
  m->frames.resize(j["frames"].size());
  for (std::size_t i = 0; i < m->frames.size(); ++i)
    MPM_RETURN_IF_ERROR(ParseFrame(r, j["frames"][i], Reader::Index("frames", i), &m->frames[i]));
  return Status::Ok();
}

// Why `path` may not be a file path of the manifest, or "" if it may.
std::string BadPath(const std::string& path) {
  if (path.empty()) return "empty";
  if (path.front() == '/') return "absolute";
  for (char c : path) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "contains a control character";
    if (c == '\\' || c == ':') return std::string("contains '") + c + "'";
  }
  std::size_t at = 0;
  while (true) {
    const std::size_t end = path.find('/', at);
    const std::string_view part = std::string_view(path).substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (part.empty()) return "has an empty component";
    if (part == "." || part == "..") return "has a \"" + std::string(part) + "\" component";
    if (end == std::string::npos) return "";
    at = end + 1;
  }
}

// The checks on values that JSON types do not express (see ParseManifest).
Status Validate(const Reader& r, const ExportManifest& m) {
  if (!std::isfinite(m.frame_duration) || m.frame_duration < 0)
    return r.Fail("frame_duration", "must be finite and >= 0");
  if (m.frame_count < 0) return r.Fail("frame_count", "must be >= 0");
  std::unordered_set<std::string> paths;
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const ManifestFrame& frame = m.frames[i];
    const std::string f = Reader::Index("frames", i);
    if (frame.index < 0 || frame.index >= m.frame_count) {
      return r.Fail(f + ".index", std::to_string(frame.index) + " is not in [0, frame_count = " +
                                      std::to_string(m.frame_count) + ")");
    }
    if (i > 0 && frame.index <= m.frames[i - 1].index) {
      return r.Fail(f + ".index", std::to_string(frame.index) + " after " +
                                      std::to_string(m.frames[i - 1].index) +
                                      ": frames must be sorted by index and unique");
    }
    if (!std::isfinite(frame.time)) return r.Fail(f + ".time", "must be finite");
    for (std::size_t k = 0; k < frame.files.size(); ++k) {
      const std::string& path = frame.files[k].path;
      const std::string p = Reader::Index(f + ".files", k) + ".path";
      if (const std::string why = BadPath(path); !why.empty())
        return r.Fail(p, "\"" + path + "\" " + why + ": expected a relative path inside the export folder");
      if (!paths.insert(path).second) return r.Fail(p, "\"" + path + "\" is listed twice");
    }
  }
  return Status::Ok();
}

Json ToJson(const ExportManifest& m) {
  Json j;
  j["manifest_version"] = kManifestVersion;
  j["scene"] = m.scene;
  j["frame_duration"] = m.frame_duration;
  j["frame_count"] = m.frame_count;
  j["materials"] = Json::array();
  for (const ManifestMaterial& e : m.materials)
    j["materials"].push_back({{"name", e.name}, {"type", e.type}});
  j["objects"] = Json::array();
  for (const ManifestObject& e : m.objects) {
    j["objects"].push_back(
        {{"name", e.name}, {"material", e.material}, {"material_type", e.material_type}});
  }
  if (!m.colliders.empty()) {
    j["colliders"] = Json::array();
    for (const ManifestCollider& e : m.colliders) j["colliders"].push_back({{"name", e.name}, {"shape", e.shape}});
  }
  j["frames"] = Json::array();
  for (const ManifestFrame& frame : m.frames) {
    Json files = Json::array();
    for (const ManifestFile& file : frame.files) {
      files.push_back({{"path", file.path},
                       {"kind", KindName(file.kind)},
                       {"object", file.object},
                       {"format", file.format},
                       {"bytes", file.bytes},
                       {"crc32", file.crc32}});
    }
    j["frames"].push_back({{"index", frame.index}, {"time", frame.time}, {"files", std::move(files)}});
  }
  return j;
}

}  // namespace

Status ExportManifest::AddFrame(ManifestFrame frame) {
  for (std::size_t a = 0; a < frame.files.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (frame.files[a].path == frame.files[b].path) {
        return InvalidArgumentError("frame " + std::to_string(frame.index) + ": file \"" +
                                    frame.files[a].path + "\" is listed twice");
      }
    }
  }
  const auto at = std::lower_bound(
      frames.begin(), frames.end(), frame.index,
      [](const ManifestFrame& f, std::int64_t index) { return f.index < index; });
  if (at != frames.end() && at->index == frame.index) {
    *at = std::move(frame);
  } else {
    frames.insert(at, std::move(frame));
  }
  return Status::Ok();
}

const ManifestFrame* ExportManifest::FindFrame(std::int64_t index) const {
  const auto at = std::lower_bound(
      frames.begin(), frames.end(), index,
      [](const ManifestFrame& f, std::int64_t i) { return f.index < i; });
  return at != frames.end() && at->index == index ? &*at : nullptr;
}

std::string EncodeManifest(const ExportManifest& manifest) {
  return ToJson(manifest).dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

Status ParseManifest(std::string_view text, std::string_view name, ExportManifest* manifest) {
  *manifest = ExportManifest();
  const Reader r(name);
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    return InvalidArgumentError(std::string(name) + ": not valid JSON: " + e.what());
  } catch (const std::exception& e) {
    return InvalidArgumentError(std::string(name) + ": " + e.what());
  }
  ExportManifest m;
  MPM_RETURN_IF_ERROR(ParseJson(r, j, &m));
  MPM_RETURN_IF_ERROR(Validate(r, m));
  *manifest = std::move(m);
  return Status::Ok();
}

Status WriteManifest(const std::filesystem::path& path, const ExportManifest& manifest) {
  if (Status s = Validate(Reader("cannot write " + path.string()), manifest); !s.ok()) return s;
  return WriteFileAtomic(path, EncodeManifest(manifest));
}

Status ReadManifest(const std::filesystem::path& path, ExportManifest* manifest) {
  namespace fs = std::filesystem;
  *manifest = ExportManifest();
  if (Status s = CheckRegularFile(path, "manifest"); !s.ok()) return s;
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return InternalError("cannot read " + path.string());
  return ParseManifest(text, path.string(), manifest);
}

}  // namespace mpm
