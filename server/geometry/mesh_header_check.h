// Counts that a mesh file declares in its header, checked before assimp sees the file.
//
// assimp's OFF and PLY readers size their arrays from the header's counts: a 309-byte OFF file
// declaring 353,535,235,358 vertices (assimp's invalid/OutOfMemory.off) makes it allocate
// 15 GB, a 26-byte "OFF400000000 1 0" 4.8 GB. This check refuses such files from their first
// bytes. Text only: no assimp here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "base/status.h"
#include "geometry/mesh_loader.h"

namespace mpm {

// `head`: the first bytes of the file (64 KiB is plenty), `total_bytes` its whole size, `format`
// the format hint or file extension (lower case, no dot; "" if none), `name` how messages name
// it. The checks follow assimp 5.2.5's own parse of these headers, so that assimp allocates
// for no count they let through; they apply wherever assimp may read the file as OFF or PLY:
// - OFF: `format` "off", or content starting with "off" in any case (assimp's signature). The
//   counts assimp reads (geometry/off_reading.h), after a UTF-8 BOM; `head` must then be the
//   whole file (CheckNeedsWholeFile), as the vertex and face lines are read too.
// - PLY: `format` "ply", or "ply" in the first 200 bytes (assimp's signature) with a first line
//   starting with "ply" in any case (assimp's magic). With `format` "ply" and no such line:
//   kInvalidArgument (not a PLY file).
// - binary glTF (first 4 bytes "glTF", any hint): the header's total length and the first
//   chunk's length must fit the file (assimp allocates the chunk's length before reading).
// Anything else, or an OFF header assimp refuses itself, passes (assimp then decides).
// - kInvalidArgument: the declared elements need more bytes than the file has (at least
//   6 bytes a vertex and 4 a face in OFF; per item of each PLY element the sum of its
//   properties' sizes, 2 bytes a property in ASCII, at least 1); a PLY header that is not text
//   lines up to an end_header line within `head` (control characters in a line, no such line:
//   assimp's reader would run past the end of the bytes or loop) or with more than one vertex
//   or face element (assimp writes them all into arrays sized for the first); an OFF line of 4096 bytes or
//   more, or more face lines without 1 to 9 indices than faces declared (assimp's reader would
//   overflow its line buffer, or count its faces below zero and read far past them).
// - kResourceExhausted: more vertices than limits.max_vertices or more faces than
//   limits.max_triangles declared.
// Whether CheckDeclaredCounts needs the whole file rather than its head (OFF: see above).
bool CheckNeedsWholeFile(std::string_view head, std::string_view format);

Status CheckDeclaredCounts(std::string_view head, std::uintmax_t total_bytes,
                           const MeshLoadLimits& limits, std::string_view format,
                           const std::string& name);

}  // namespace mpm
