// The format hints the mesh fuzz target picks from: input byte 0 modulo the list's size is the
// index, the rest of the input the mesh bytes (fuzz_corpus writes seeds in that form). "" lets
// assimp guess the format from the content, as LoadMeshBytes does for an empty hint. The list
// holds the formats read (geometry/mesh_loader.h kMeshFormats) and, so that their refusal
// stays tested, some that assimp 5.2.5 reads but the loader refuses (x, ase, dae, ...).
#pragma once

#include <array>
#include <string_view>

namespace mpm::fuzz {

inline constexpr std::array<std::string_view, 24> kMeshFormats = {
    "obj", "ply", "stl", "off", "nff", "glb", "gltf", "3ds", "x",    "ase", "ac",  "dae",
    "fbx", "smd", "ms3d", "lwo", "b3d", "amf", "3mf", "ogex", "xgl", "md5mesh", "raw", ""};

}  // namespace mpm::fuzz
