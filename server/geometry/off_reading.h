// assimp 5.2.5's OFF reader (code/AssetLib/OFF/OFFLoader.cpp) mirrored on text, without assimp:
// the counts it allocates for and the two ways its body loop goes wrong, so that
// mesh_header_check.h can refuse such files before assimp reads them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace mpm {

struct OffReading {
  bool header = false;            // false: assimp refuses the header itself (nothing else set)
  double vertices = 0, faces = 0;  // the counts as declared (assimp wraps them to 32 bits)
  // 1-based number of a vertex or face line of 4096 bytes or more (assimp's line buffer
  // overflows), or 0.
  std::size_t long_line = 0;
  // More face lines without 1 to 9 indices than faces declared: assimp counts its faces down
  // for each and wraps below zero (then reads far past its face array).
  bool face_count_wraps = false;
};

// Reads `text` (the whole file, after a UTF-8 BOM; `total_bytes` its size) as assimp does: the
// header (after blanks and '#' lines the optional prefixes ST, C, N, 4 and n, then "OFF",
// optional: without it the counts come first; a dimension after n; the counts, each the digits
// up to the next non-digit), then as many vertex lines as declared and the face lines.
OffReading ReadOff(std::string_view text, std::uintmax_t total_bytes);

}  // namespace mpm
