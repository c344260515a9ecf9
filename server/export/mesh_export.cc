#include "export/mesh_export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <new>

#include <Eigen/Geometry>
#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "export/obj_writer.h"

namespace mpm {
namespace {

// assimp's names hold at most MAXLEN - 1 bytes.
constexpr std::size_t kMaxName = 1000;

// The assimp exporter of PLY and GLB (OBJ is ours: obj_writer.h).
const char* ExportId(MeshFormat format) { return format == MeshFormat::kPly ? "plyb" : "glb2"; }

// `name` with whitespace and control bytes replaced by '_', cut to kMaxName; `fallback` if empty.
std::string CleanName(std::string_view name, std::string_view fallback) {
  if (name.empty()) name = fallback;
  std::string out(name.substr(0, kMaxName));
  for (char& c : out) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f) c = '_';
  }
  return out.empty() ? "object" : out;
}

// Area-weighted vertex normals (the cross products summed), unit length; +z where a vertex
// touches only degenerate triangles (or none).
std::vector<Eigen::Vector3f> VertexNormals(const SurfaceMesh& mesh) {
  std::vector<Eigen::Vector3f> normals(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.vertices[t[0]];
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
    for (std::uint32_t v : t) normals[v] += n;
  }
  for (Eigen::Vector3f& n : normals) {
    const float length = n.norm();
    n = length > 0 && std::isfinite(length) ? Eigen::Vector3f(n / length) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

// One node (the object) holding one mesh with one material. The scene owns everything.
std::unique_ptr<aiScene> BuildScene(const SurfaceMesh& mesh,
                                    const std::vector<Eigen::Vector3f>& normals,
                                    const std::string& object, const std::string& material) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode(object);
  scene->mMaterials = new aiMaterial*[1]();
  scene->mNumMaterials = 1;
  scene->mMaterials[0] = new aiMaterial();
  const aiString material_name(material);
  scene->mMaterials[0]->AddProperty(&material_name, AI_MATKEY_NAME);

  scene->mMeshes = new aiMesh*[1]();
  scene->mNumMeshes = 1;
  aiMesh* out = scene->mMeshes[0] = new aiMesh();
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mRootNode->mNumMeshes = 1;
  out->mName = aiString(object);
  out->mMaterialIndex = 0;
  out->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;

  const unsigned v_count = static_cast<unsigned>(mesh.vertices.size());
  out->mVertices = new aiVector3D[v_count];
  out->mNormals = new aiVector3D[v_count];
  out->mNumVertices = v_count;
  for (unsigned v = 0; v < v_count; ++v) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    const Eigen::Vector3f& n = normals[v];
    out->mVertices[v] = aiVector3D(p.x(), p.y(), p.z());
    out->mNormals[v] = aiVector3D(n.x(), n.y(), n.z());
  }
  const unsigned t_count = static_cast<unsigned>(mesh.triangles.size());
  out->mFaces = new aiFace[t_count];
  out->mNumFaces = t_count;
  for (unsigned t = 0; t < t_count; ++t) {
    aiFace& face = out->mFaces[t];
    face.mIndices = new unsigned[3];
    face.mNumIndices = 3;
    for (int c = 0; c < 3; ++c) face.mIndices[c] = mesh.triangles[t][c];
  }
  return scene;
}

// The files of a mesh without triangles (see the header; OBJ's: obj_writer.h).
std::string EmptyPly() {
  return "ply\n"
         "format binary_little_endian 1.0\n"
         "comment mpm-service: object without a surface in this frame\n"
         "element vertex 0\n"
         "property float x\nproperty float y\nproperty float z\n"
         "property float nx\nproperty float ny\nproperty float nz\n"
         "element face 0\n"
         "property list uchar int vertex_index\n"
         "end_header\n";
}

void AppendU32(std::uint32_t value, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xff));
}

std::string EmptyGlb(const std::string& object, const std::string& material) {
  nlohmann::ordered_json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", "mpm-service"}};
  gltf["scene"] = 0;
  gltf["scenes"] = nlohmann::ordered_json::array({{{"nodes", {0}}}});
  gltf["nodes"] = nlohmann::ordered_json::array({{{"name", object}}});
  gltf["materials"] = nlohmann::ordered_json::array(
      {{{"name", material}, {"pbrMetallicRoughness", {{"metallicFactor", 0.0}}}}});
  std::string json = gltf.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  json.append((4 - json.size() % 4) % 4, ' ');  // chunks are 4-byte aligned, padded by spaces
  std::string glb = "glTF";
  AppendU32(2, &glb);
  AppendU32(static_cast<std::uint32_t>(12 + 8 + json.size()), &glb);
  AppendU32(static_cast<std::uint32_t>(json.size()), &glb);
  glb += "JSON";
  return glb + json;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

Status ParseMeshFormat(std::string_view text, MeshFormat* format) {
  std::string name = Lower(text);
  if (!name.empty() && name.front() == '.') name.erase(0, 1);
  for (MeshFormat f : {MeshFormat::kObj, MeshFormat::kPly, MeshFormat::kGlb}) {
    if (name == MeshFormatName(f)) {
      *format = f;
      return Status::Ok();
    }
  }
  return InvalidArgumentError("unknown mesh format \"" + std::string(text) +
                              "\": expected \"obj\", \"ply\" or \"glb\"");
}

std::string_view MeshFormatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj: return "obj";
    case MeshFormat::kPly: return "ply";
    case MeshFormat::kGlb: return "glb";
  }
  return "";
}

std::string_view MeshFormatExtension(MeshFormat format) { return MeshFormatName(format); }

Status CheckSurfaceMesh(const SurfaceMesh& mesh) {
  const std::size_t v_count = mesh.vertices.size();
  if (v_count > UINT32_MAX)
    return InvalidArgumentError("surface mesh: " + std::to_string(v_count) + " vertices is over 2^32 - 1");
  if (!mesh.normals.empty() && mesh.normals.size() != v_count) {
    return InvalidArgumentError("surface mesh: " + std::to_string(mesh.normals.size()) +
                                " normals for " + std::to_string(v_count) + " vertices");
  }
  for (std::size_t v = 0; v < v_count; ++v) {
    if (!mesh.vertices[v].allFinite()) {
      return InvalidArgumentError("surface mesh: vertex " + std::to_string(v) +
                                  " has a non-finite coordinate");
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (std::uint32_t v : mesh.triangles[t]) {
      if (v >= v_count) {
        return InvalidArgumentError("surface mesh: triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(v) + " of " +
                                    std::to_string(v_count));
      }
    }
  }
  return Status::Ok();
}

Status EncodeMesh(const SurfaceMesh& mesh, MeshFormat format, std::string_view object_name,
                  std::string_view material_name, std::string* bytes) {
  bytes->clear();
  if (Status s = CheckSurfaceMesh(mesh); !s.ok()) return s;
  const std::string object = CleanName(object_name, "object");
  const std::string material = CleanName(material_name, object);
  if (mesh.triangles.empty() && format != MeshFormat::kObj) {
    *bytes = format == MeshFormat::kPly ? EmptyPly() : EmptyGlb(object, material);
    return Status::Ok();
  }
  const std::string what = std::string("cannot export ") + std::string(MeshFormatName(format)) +
                           " mesh of \"" + object + "\"";
  try {
    const std::vector<Eigen::Vector3f> computed =
        mesh.normals.empty() && !mesh.triangles.empty() ? VertexNormals(mesh)
                                                         : std::vector<Eigen::Vector3f>();
    const std::vector<Eigen::Vector3f>& normals = mesh.normals.empty() ? computed : mesh.normals;
    if (format == MeshFormat::kObj) {
      WriteObj(mesh.vertices, normals, mesh.triangles, object, material, bytes);
      return Status::Ok();
    }
    const std::unique_ptr<aiScene> scene = BuildScene(mesh, normals, object, material);
    Assimp::Exporter exporter;
    const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), ExportId(format), 0);
    if (blob == nullptr) {
      const char* error = exporter.GetErrorString();
      return InternalError(what + ": assimp: " +
                           (error != nullptr && *error != '\0' ? error : "unknown error"));
    }
    bytes->assign(static_cast<const char*>(blob->data), blob->size);
  } catch (const std::bad_alloc&) {
    bytes->clear();
    return {StatusCode::kResourceExhausted, what + ": out of memory"};
  } catch (const std::exception& e) {
    bytes->clear();
    return InternalError(what + ": " + e.what());
  }
  return Status::Ok();
}

Status WriteMesh(const SurfaceMesh& mesh, MeshFormat format, const std::filesystem::path& path,
                 std::string_view object_name, std::string_view material_name,
                 FileDigest* digest) {
  std::string bytes;
  if (Status s = EncodeMesh(mesh, format, object_name, material_name, &bytes); !s.ok()) {
    return {s.code(), "cannot write " + path.string() + ": " + s.message()};
  }
  return WriteFileAtomic(path, bytes, digest);
}

}  // namespace mpm
