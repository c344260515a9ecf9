// Surface meshes out as OBJ (our own writer, obj_writer.h), binary PLY and glTF 2.0 binary (GLB)
// (assimp's exporters), one mesh per file, for one object in one frame (file names:
// export_names.h). assimp stays inside mesh_export.cc.
//
// What each format holds (positions and normals are float32, the mesh's units: m):
// - kObj (obj_writer.h, text, exact layout there): a comment header, `v x y z` and `vn x y z`
//   in the shortest text that strtof reads back as the same floats (at most 9 significant
//   digits, std::to_chars: the same bytes under any locale), `g <object>`, `usemtl <material>`
//   and `f a//a b//b c//c` faces sharing indices, 1-based, counter-clockwise from outside.
//   Vertices no triangle uses are left out, the others keep the mesh's order (all used: the
//   same order as PLY and GLB). No .mtl file is written and no `mtllib` line: readers (Blender,
//   assimp) create a plain material of that name. Our own writer: assimp's OBJ exporter took
//   0.45 s of CPU for surface_bench's 162k-vertex export ball (and merged equal normals, so
//   its faces were `f a//b`), ours 35 ms.
// - kPly (assimp "plyb"): binary_little_endian 1.0, `element vertex V` with float x y z nx ny
//   nz, `element face T` with `list uchar int vertex_index`; vertex order kept. PLY has no
//   object or material names (the file name and the manifest carry them).
// - kGlb (assimp "glb2"): glTF 2.0 binary (magic "glTF", version 2), one node named after the
//   object holding one mesh of the same name with one triangle primitive (POSITION, NORMAL,
//   uint32 indices) and one PBR material (white, metallic 0, roughness 1) of the material's
//   name. The Khronos glTF validator reports no errors or warnings (one info: it cannot check
//   assimp's FB_ngon_encoding, listed in extensionsUsed with KHR_materials_volume; neither is
//   required, so Blender's importer, File > Import > glTF 2.0, takes the file). glTF's +Y up is
//   the scene's.
// Names: whitespace and control characters in object and material names become '_' (an OBJ
// `g` name ends at a space and a newline would start a new statement).
//
// A mesh with no triangles (an object that left the domain or has no surface this frame) still
// gives a valid file, written by us, so that a frame sequence has no holes:
// - OBJ: the comment "# mpm-service: object without a surface in this frame", `g <object>` and
//   `usemtl <material>`, no vertices or faces.
// - PLY: the same header as a full file with `element vertex 0` and `element face 0`.
// - GLB: a JSON chunk only: one node named after the object without a mesh (Blender: an empty)
//   and the material; no buffers (glTF forbids empty ones).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "base/checksum.h"
#include "base/status.h"
#include "surface/surface_mesh.h"

namespace mpm {

enum class MeshFormat { kObj, kPly, kGlb };

// Parses "obj", "ply" or "glb" (case-insensitive, a leading dot allowed) into *format;
// kInvalidArgument naming the text and the choices otherwise.
Status ParseMeshFormat(std::string_view text, MeshFormat* format);
// "obj", "ply", "glb": the name ParseMeshFormat takes and the manifest's `format`.
std::string_view MeshFormatName(MeshFormat format);
// The file extension without the dot (same as the name): "obj", "ply", "glb".
std::string_view MeshFormatExtension(MeshFormat format);

// kInvalidArgument (naming the vertex or triangle) unless every vertex is finite, normals are
// empty or one per vertex, and every triangle index is below the vertex count.
Status CheckSurfaceMesh(const SurfaceMesh& mesh);

// Encodes `mesh` as one file of `format` into *bytes (replaced). `object_name` names the node
// and the mesh; `material_name` the material (empty: the object's name). Normals: the mesh's,
// or, when it has none, area-weighted vertex normals of its triangles. Errors: CheckSurfaceMesh's;
// kInternal with assimp's message if its exporter (PLY, GLB) fails; kResourceExhausted when out
// of memory.
Status EncodeMesh(const SurfaceMesh& mesh, MeshFormat format, std::string_view object_name,
                  std::string_view material_name, std::string* bytes);

// EncodeMesh, then an atomic write to `path` (atomic_file.h: temporary file, fsync, rename; on
// failure nothing is left behind and the Status names `path` and the reason). digest (may be
// null) gets the written file's size and CRC-32 for the manifest.
Status WriteMesh(const SurfaceMesh& mesh, MeshFormat format, const std::filesystem::path& path,
                 std::string_view object_name, std::string_view material_name = {},
                 FileDigest* digest = nullptr);

}  // namespace mpm
