// Loading triangle meshes from files or bytes (OBJ, PLY, STL, OFF, NFF, glTF / GLB, FBX:
// kMeshFormats) into our own TriMesh. assimp stays inside mesh_loader.cc.
//
// Formats: only those of kMeshFormats, the ones documented, tested and fuzzed without a
// finding behind our checks (tests/fuzz/mesh_fuzz, README "Fuzzing"). assimp 5.2.5's other
// importers are removed from every load, so that neither a file extension, a format hint nor
// assimp's guess from the content reaches them: fuzzing crashed several within minutes (MD5
// and ASE read out of bounds, OpenGEX aborts on an assertion, DirectX, Collada and 3DS files
// of a few KiB take gigabytes).
//
// What a load gives:
// - Every mesh of the scene, with its node transforms applied, merged into one TriMesh in the
//   file's units. Polygons are triangulated; points and lines are dropped with a warning.
// - Only positions: normals, texture coordinates, colours, materials and animations are
//   discarded, and vertices at the same position are merged (within a mesh by assimp, across
//   meshes when bitwise equal), so a closed model loads as a closed mesh whatever its format.
// - OBJ: exactly the file's `v` statements, in file order, unreferenced vertices included
//   (bunny.obj: 35,947), so that "one particle per OBJ vertex" holds. Faces are assimp's,
//   mapped back to file vertices by position (see obj_vertices.h); where that mapping is not
//   possible the vertices are assimp's (referenced only, face order) and a warning says so.
//   Two `v` statements at one position both stay; faces use the first.
// Errors (the message names the file, or "mesh bytes (format "glb")"):
// - kNotFound: the file does not exist.
// - kInvalidArgument: assimp cannot read it (assimp's own message follows), no triangles,
//   a non-finite coordinate, a bad format hint, a format (extension or hint) not in
//   kMeshFormats, header counts the file is too small for.
// - kResourceExhausted: over a MeshLoadLimits field (the message names the field and count).
// Memory: OFF and PLY headers are checked against the limits before assimp allocates (see
// mesh_header_check.h); the other limits apply after import, so a crafted file in another
// format (e.g. FBX compressed arrays) can still make assimp allocate far more than its size
// before the load fails.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "geometry/tri_mesh.h"

namespace mpm {

// The formats read from files, by file extension or format hint (lower case, no dot).
inline constexpr std::array<std::string_view, 8> kMeshFormats = {"obj", "ply", "stl", "off",
                                                                 "nff", "glb", "gltf", "fbx"};
// The formats read from bytes (LoadMeshBytes: what a remote client can send): kMeshFormats
// without glTF / GLB, whose assimp 5.2.5 importer mesh_fuzz crashed (SEGV on a LINE_LOOP
// primitive with a short byteStride) and made allocate a declared 1.7 GB chunk within minutes.
// glTF files are still read from the server's own mesh folders (trusted content).
inline constexpr std::array<std::string_view, 6> kMeshBytesFormats = {"obj", "ply", "stl",
                                                                      "off", "nff", "fbx"};

struct MeshLoadLimits {
  std::size_t max_vertices = 5'000'000;    // as imported (OBJ: `v` statements)
  std::size_t max_triangles = 10'000'000;  // after triangulation
  std::size_t max_bytes = 256 << 20;       // size of the file or byte string itself; buffers a
                                           // file refers to (.bin, .mtl) are not counted
};

// Loads the mesh file at `path`. Files it refers to (OBJ .mtl, glTF .bin) are read relative to
// it. On success *mesh holds at least one triangle; warnings (may be null) gets one line per
// thing dropped or guessed. On error *mesh is empty.
Status LoadMeshFile(const std::string& path, const MeshLoadLimits& limits, TriMesh* mesh,
                    std::vector<std::string>* warnings);

// Loads a mesh from `bytes` in memory. `format_hint` is the file extension the bytes would
// have (one of kMeshBytesFormats; a leading dot and upper case are accepted; empty lets assimp
// guess from the content among those formats). The bytes must be self-contained: references to other
// files (mtllib, external glTF buffers, textures) are never opened, so a remote scene cannot
// make the server read local files. Same results and errors as LoadMeshFile otherwise.
Status LoadMeshBytes(const std::string& bytes, const std::string& format_hint,
                     const MeshLoadLimits& limits, TriMesh* mesh,
                     std::vector<std::string>* warnings);

}  // namespace mpm
