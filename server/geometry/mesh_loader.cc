#include "geometry/mesh_loader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <span>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <assimp/BaseImporter.h>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "geometry/mesh_header_check.h"
#include "geometry/obj_vertices.h"
#include "base/message_text.h"
#include "base/regular_file.h"

namespace mpm {
namespace {

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices | aiProcess_SortByPType |
                                  aiProcess_RemoveComponent | aiProcess_ValidateDataStructure;

// Everything but positions and faces, so that JoinIdenticalVertices merges by position and
// PreTransformVertices merges all meshes (one default material left).
constexpr int kRemovedComponents =
    aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
    aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
    aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS;

// OBJ file vertices match imported ones within this fraction of the largest coordinate
// (assimp parses to float; we parse to double).
constexpr double kObjMatchTolerance = 1e-6;

// Bytes of a non-OBJ file read for CheckDeclaredCounts (all of it where it needs them).
constexpr std::uintmax_t kHeadBytes = 64 << 10;

Status ResourceExhausted(std::string message) {
  return {StatusCode::kResourceExhausted, std::move(message)};
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// An IOSystem that serves one file from memory and refuses every other path.
class SingleBufferIOSystem : public Assimp::IOSystem {
 public:
  SingleBufferIOSystem(std::string name, const std::string& bytes)
      : name_(std::move(name)), bytes_(bytes) {}

  bool Exists(const char* file) const override { return name_ == file; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    if (name_ != file || std::strchr(mode, 'w') != nullptr) return nullptr;
    return new Assimp::MemoryIOStream(reinterpret_cast<const std::uint8_t*>(bytes_.data()),
                                      bytes_.size());
  }
  void Close(Assimp::IOStream* stream) override { delete stream; }

 private:
  std::string name_;
  const std::string& bytes_;
};

using Formats = std::span<const std::string_view>;

bool IsReadFormat(std::string_view format, Formats formats) {
  return std::find(formats.begin(), formats.end(), format) != formats.end();
}

// INVALID_ARGUMENT unless `format` (an extension, lower case, no dot) is empty or read.
Status CheckFormat(const std::string& format, const std::string& name, Formats read) {
  if (format.empty() || IsReadFormat(format, read)) return Status::Ok();
  std::string formats;
  for (std::string_view f : read) (formats += formats.empty() ? "" : ", ") += f;
  std::string message = name + ": format not read (formats read: " + formats + ")";
  if (read.size() < kMeshFormats.size() && IsReadFormat(format, kMeshFormats))
    message += "; glb and gltf are read only from files in the server's mesh folders";
  return InvalidArgumentError(message);
}

// Removes (and deletes) every importer that reads none of `formats`, so that neither a hint
// nor assimp's guess from the content reaches them.
void KeepReadFormatImporters(Assimp::Importer* importer, Formats formats) {
  for (std::size_t i = importer->GetImporterCount(); i-- > 0;) {
    std::istringstream extensions(importer->GetImporterInfo(i)->mFileExtensions);
    bool read = false;
    for (std::string e; extensions >> e;) read |= IsReadFormat(e, formats);
    if (read) continue;
    Assimp::BaseImporter* unread = importer->GetImporter(i);
    importer->UnregisterLoader(unread);  // gives it back to us
    delete unread;
  }
}

void Configure(Assimp::Importer* importer, Formats formats) {
  KeepReadFormatImporters(importer, formats);
  importer->SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, kRemovedComponents);
  // Points and lines stay as their own meshes (SortByPType splits them out) so that the
  // conversion below can count what it drops.
  importer->SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, 0);
}

// Counts of the primitives of a scene by kind; a mesh without faces counts as points.
struct Primitives {
  std::size_t points = 0, lines = 0, polygons = 0;
};

Primitives CountPrimitives(const aiScene& scene) {
  Primitives count;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* in = scene.mMeshes == nullptr ? nullptr : scene.mMeshes[m];
    if (in == nullptr) continue;
    if (in->mFaces == nullptr || in->mNumFaces == 0) {
      count.points += in->mNumVertices;
      continue;
    }
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const unsigned n = in->mFaces[f].mNumIndices;
      (n == 1 ? count.points : n == 2 ? count.lines : count.polygons) += n > 0;
    }
  }
  return count;
}

std::string DroppedWarning(const std::string& name, const Primitives& count) {
  return name + ": dropped " + std::to_string(count.points) + " points and " +
         std::to_string(count.lines) + " line segments (only triangles are kept)";
}

// Runs `read` (an assimp ReadFile call without post-processing), checks that there is
// something to triangulate, then post-processes (validation first). A null scene or an
// exception becomes a Status with assimp's message.
template <typename Read>
Status Import(const std::string& name, Assimp::Importer* importer, Read read, const aiScene** scene,
              std::vector<std::string>* warnings) {
  auto failure = [&](std::string what) {
    return InvalidArgumentError("cannot import " + name + ": " + what);
  };
  try {
    *scene = read();
    if (*scene != nullptr) {
      const Primitives raw = CountPrimitives(**scene);
      if (raw.polygons == 0) {
        if (warnings != nullptr && raw.points + raw.lines > 0)
          warnings->push_back(DroppedWarning(name, raw));
        return InvalidArgumentError(name + " contains no triangles");
      }
      *scene = importer->ApplyPostProcessing(kImportFlags);
    }
  } catch (const std::bad_alloc&) {
    return ResourceExhausted("cannot import " + name + ": out of memory");
  } catch (const std::exception& e) {
    return failure(e.what());
  } catch (...) {
    return failure("unknown error");
  }
  if (*scene == nullptr) {
    const char* error = importer->GetErrorString();
    return failure(error != nullptr && *error != '\0' ? error : "unknown error");
  }
  return Status::Ok();
}

// Where each imported vertex goes in the TriMesh: an index per vertex of each mesh.
using VertexMap = std::vector<std::vector<int>>;

// Merges bitwise-equal positions across meshes (-0 equals +0).
void WeldVertices(const aiScene& scene, const std::vector<unsigned>& tri_meshes, TriMesh* mesh,
                  VertexMap* map) {
  using Key = std::array<ai_real, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return std::hash<std::string_view>()(
          std::string_view(reinterpret_cast<const char*>(k.data()), sizeof(Key)));
    }
  };
  std::unordered_map<Key, int, KeyHash> index_of;
  for (unsigned m : tri_meshes) {
    const aiMesh& in = *scene.mMeshes[m];
    std::vector<int>& to = (*map)[m];
    to.resize(in.mNumVertices);
    for (unsigned v = 0; v < in.mNumVertices; ++v) {
      const aiVector3D& p = in.mVertices[v];
      const Key key = {p.x + ai_real(0), p.y + ai_real(0), p.z + ai_real(0)};
      const auto [it, inserted] =
          index_of.try_emplace(key, static_cast<int>(mesh->vertices.size()));
      if (inserted) mesh->vertices.emplace_back(p.x, p.y, p.z);
      to[v] = it->second;
    }
  }
}

// Replaces the vertices by the OBJ file's own list; false if some imported vertex has no
// file vertex at its position.
bool UseObjFileVertices(const aiScene& scene, const std::vector<unsigned>& tri_meshes,
                        const std::vector<Vec3d>& file_vertices, TriMesh* mesh, VertexMap* map) {
  std::vector<Vec3d> imported;
  double scale = 0;
  for (const Vec3d& p : file_vertices) {
    if (p.allFinite()) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  }
  for (unsigned m : tri_meshes) {
    const aiMesh& in = *scene.mMeshes[m];
    for (unsigned v = 0; v < in.mNumVertices; ++v)
      imported.emplace_back(in.mVertices[v].x, in.mVertices[v].y, in.mVertices[v].z);
  }
  std::vector<int> index;
  const double tolerance = kObjMatchTolerance * std::max(scale, 1e-30);
  if (!MatchPositions(file_vertices, imported, tolerance, &index)) return false;
  std::size_t at = 0;
  for (unsigned m : tri_meshes) {
    std::vector<int>& to = (*map)[m];
    to.assign(index.begin() + at, index.begin() + at + scene.mMeshes[m]->mNumVertices);
    at += scene.mMeshes[m]->mNumVertices;
  }
  mesh->vertices = file_vertices;
  return true;
}

// Converts an imported scene into *mesh. `obj_text` is the OBJ file's text, or null for
// other formats.
Status Convert(const aiScene& scene, const std::string& name, const std::string* obj_text,
               const MeshLoadLimits& limits, TriMesh* mesh, std::vector<std::string>* warnings) {
  auto warn = [&](std::string w) {
    if (warnings != nullptr) warnings->push_back(std::move(w));
  };
  // Sort the meshes into triangle meshes and dropped primitives.
  std::vector<unsigned> tri_meshes;
  std::size_t triangles = 0, vertices = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh* in = scene.mMeshes[m];
    if (in->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) {
      tri_meshes.push_back(m);
      vertices += in->mNumVertices;
      for (unsigned f = 0; f < in->mNumFaces; ++f) triangles += in->mFaces[f].mNumIndices == 3;
    }
  }
  if (const Primitives count = CountPrimitives(scene); count.points + count.lines > 0)
    warn(DroppedWarning(name, count));
  if (triangles == 0) return InvalidArgumentError(name + " contains no triangles");
  if (triangles > limits.max_triangles) {
    return ResourceExhausted(
        name + " has " + std::to_string(triangles) +
        " triangles, over the limit max_triangles = " + std::to_string(limits.max_triangles));
  }

  // Vertices: the OBJ file's own list, else the imported ones welded across meshes.
  VertexMap map(scene.mNumMeshes);
  bool vertices_set = false;
  if (obj_text != nullptr) {
    std::vector<Vec3d> file_vertices;
    if (ScanObjVertices(*obj_text, &file_vertices)) {
      if (file_vertices.size() > limits.max_vertices) {
        return ResourceExhausted(
            name + " has " + std::to_string(file_vertices.size()) +
            " vertices, over the limit max_vertices = " + std::to_string(limits.max_vertices));
      }
      vertices_set = UseObjFileVertices(scene, tri_meshes, file_vertices, mesh, &map);
    }
    if (!vertices_set) {
      warn(name + ": OBJ vertex list not matched; vertices are those faces use, in face order");
    }
  }
  if (!vertices_set) {
    if (vertices > limits.max_vertices) {
      return ResourceExhausted(
          name + " has " + std::to_string(vertices) +
          " vertices, over the limit max_vertices = " + std::to_string(limits.max_vertices));
    }
    WeldVertices(scene, tri_meshes, mesh, &map);
  }
  for (std::size_t v = 0; v < mesh->vertices.size(); ++v) {
    if (!mesh->vertices[v].allFinite()) {
      mesh->vertices.clear();
      return InvalidArgumentError(name + ": vertex " + std::to_string(v) +
                                  " has a non-finite coordinate");
    }
  }

  // Triangles, in mesh then face order.
  mesh->triangles.reserve(triangles);
  for (unsigned m : tri_meshes) {
    const aiMesh& in = *scene.mMeshes[m];
    for (unsigned f = 0; f < in.mNumFaces; ++f) {
      const aiFace& face = in.mFaces[f];
      if (face.mNumIndices != 3) continue;
      Eigen::Vector3i t;
      for (int c = 0; c < 3; ++c) {
        if (face.mIndices[c] >= in.mNumVertices) {
          *mesh = TriMesh();
          return InvalidArgumentError(name + ": face index out of range");
        }
        t(c) = map[m][face.mIndices[c]];
      }
      mesh->triangles.push_back(t);
    }
  }
  return Status::Ok();
}

}  // namespace

Status LoadMeshFile(const std::string& path, const MeshLoadLimits& limits, TriMesh* mesh,
                    std::vector<std::string>* warnings) {
  namespace fs = std::filesystem;
  *mesh = TriMesh();
  if (Status s = CheckRegularFile(path, "mesh file"); !s.ok()) return s;
  std::error_code error;
  const std::uintmax_t bytes = fs::file_size(path, error);
  if (error) return InvalidArgumentError("cannot read " + path + ": " + error.message());
  if (bytes > limits.max_bytes) {
    return ResourceExhausted(
        path + " is " + std::to_string(bytes) +
        " bytes, over the limit max_bytes = " + std::to_string(limits.max_bytes));
  }
  // The head for the declared counts; OBJ: the whole text, for the file's own vertex list.
  std::string format = Lower(fs::path(path).extension().string());
  if (!format.empty()) format.erase(0, 1);  // the dot
  if (Status s = CheckFormat(format, path, kMeshFormats); !s.ok()) return s;
  const bool obj = format == "obj";
  std::string text(obj ? bytes : std::min<std::uintmax_t>(bytes, kHeadBytes), '\0');
  std::ifstream in(path, std::ios::binary);
  if (!in.read(text.data(), static_cast<std::streamsize>(text.size())))
    return InvalidArgumentError("cannot read " + path);
  if (text.size() < bytes && CheckNeedsWholeFile(text, format)) {
    text.resize(bytes);
    if (!in.read(text.data() + kHeadBytes, static_cast<std::streamsize>(bytes - kHeadBytes)))
      return InvalidArgumentError("cannot read " + path);
  }
  in.close();
  if (Status s = CheckDeclaredCounts(text, bytes, limits, format, path); !s.ok()) return s;

  Assimp::Importer importer;
  Configure(&importer, kMeshFormats);
  const aiScene* scene = nullptr;
  if (Status s = Import(
          path, &importer, [&] { return importer.ReadFile(path, 0); }, &scene, warnings);
      !s.ok()) {
    return s;
  }
  Status s = Convert(*scene, path, obj ? &text : nullptr, limits, mesh, warnings);
  if (!s.ok()) *mesh = TriMesh();
  return s;
}

Status LoadMeshBytes(const std::string& bytes, const std::string& format_hint,
                     const MeshLoadLimits& limits, TriMesh* mesh,
                     std::vector<std::string>* warnings) {
  *mesh = TriMesh();
  std::string hint = Lower(format_hint);
  if (!hint.empty() && hint[0] == '.') hint.erase(0, 1);
  const std::string name = "mesh bytes (format \"" + hint + "\")";
  if (hint.size() > 16 ||
      !std::all_of(hint.begin(), hint.end(), [](unsigned char c) { return std::isalnum(c); })) {
    return InvalidArgumentError("bad mesh format hint \"" + CapEcho(format_hint) +
                                "\": expected a file extension such as \"obj\" or \"ply\"");
  }
  if (Status s = CheckFormat(hint, name, kMeshBytesFormats); !s.ok()) return s;
  if (bytes.size() > limits.max_bytes) {
    return ResourceExhausted(
        name + " is " + std::to_string(bytes.size()) +
        " bytes, over the limit max_bytes = " + std::to_string(limits.max_bytes));
  }
  if (bytes.empty()) return InvalidArgumentError(name + " is empty");
  if (Status s = CheckDeclaredCounts(bytes, bytes.size(), limits, hint, name); !s.ok()) return s;

  Assimp::Importer importer;
  Configure(&importer, kMeshBytesFormats);
  const std::string file = hint.empty() ? "mesh" : "mesh." + hint;
  importer.SetIOHandler(new SingleBufferIOSystem(file, bytes));  // the importer owns it
  const aiScene* scene = nullptr;
  if (Status s = Import(
          name, &importer, [&] { return importer.ReadFile(file, 0); }, &scene, warnings);
      !s.ok()) {
    return s;
  }
  Status s = Convert(*scene, name, hint == "obj" ? &bytes : nullptr, limits, mesh, warnings);
  if (!s.ok()) *mesh = TriMesh();
  return s;
}

}  // namespace mpm
