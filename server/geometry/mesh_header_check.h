// Counts that a mesh file declares in its header, checked before assimp sees the file.
//
// assimp's OFF and PLY readers size their arrays from the header's counts: a 309-byte OFF file
// declaring 353,535,235,358 vertices (assimp's invalid/OutOfMemory.off) makes it allocate
// 15 GB. This check refuses such files from their first bytes. Text only: no assimp here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "base/status.h"
#include "geometry/mesh_loader.h"

namespace mpm {

// `head`: the first bytes of the file (64 KiB is plenty), `total_bytes` its whole size, `name`
// how messages name it. Recognises OFF (first token ends in "OFF": OFF, COFF, NOFF, STOFF,
// 4OFF, nOFF) and PLY ("ply" then the header up to end_header) by content, whatever the file
// extension; anything else, or a header it cannot read otherwise, passes (assimp then decides).
// - kInvalidArgument: the declared elements need more bytes than the file has (at least
//   6 bytes a vertex and 4 a face in OFF; per PLY element the sum of its properties' sizes,
//   2 bytes a property in ASCII); a PLY header that is not text lines up to an end_header
//   line within `head` (control characters in a line, no such line: assimp's reader would run
//   past the end of the bytes or loop).
// - kResourceExhausted: more vertices than limits.max_vertices or more faces than
//   limits.max_triangles declared.
Status CheckDeclaredCounts(std::string_view head, std::uintmax_t total_bytes,
                           const MeshLoadLimits& limits, const std::string& name);

}  // namespace mpm
