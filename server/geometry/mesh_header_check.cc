#include "geometry/mesh_header_check.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <sstream>

#include "geometry/off_reading.h"

#include "base/message_text.h"

namespace mpm {
namespace {

// assimp's signature check reads this many bytes (BaseImporter::SearchFileHeaderForToken).
constexpr std::size_t kSignatureBytes = 200;

bool StartsWithNoCase(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() &&
         std::equal(prefix.begin(), prefix.end(), text.begin(),
                    [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); });
}

// The value of the decimal digits at the start of `s` (0 if none), as a double: what assimp's
// strtoul10 reads, before it wraps to 32 bits.
double LeadingNumber(std::string_view s) {
  double v = 0;
  for (std::size_t i = 0; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) v = v * 10 + (s[i] - '0');
  return v;
}

Status CheckCounts(double vertices, double faces, double min_bytes, std::uintmax_t total_bytes,
                   const MeshLoadLimits& limits, const std::string& name) {
  if (min_bytes > double(total_bytes)) {
    return InvalidArgumentError(name + " declares " + FormatNumber(vertices) + " vertices and " +
                                FormatNumber(faces) + " faces, more than its " +
                                std::to_string(total_bytes) + " bytes can hold");
  }
  if (vertices > double(limits.max_vertices)) {
    return {StatusCode::kResourceExhausted,
            name + " has " + FormatNumber(vertices) +
                " vertices, over the limit max_vertices = " + std::to_string(limits.max_vertices)};
  }
  if (faces > double(limits.max_triangles)) {
    return {StatusCode::kResourceExhausted,
            name + " has " + FormatNumber(faces) +
                " faces, over the limit max_triangles = " + std::to_string(limits.max_triangles)};
  }
  return Status::Ok();
}

constexpr double kOffVertexBytes = 6, kOffFaceBytes = 4;

// What assimp 5.2.5's OFF reader would make of the file (off_reading.h), after the UTF-8 BOM
// its text reading drops (UTF-16 and UTF-32 data keep their BOM, which no OFF header starts
// with). `head` must be the whole file (CheckNeedsWholeFile).
Status CheckOff(std::string_view head, std::uintmax_t total_bytes, const MeshLoadLimits& limits,
                const std::string& name) {
  if (head.starts_with("\xEF\xBB\xBF")) head.remove_prefix(3);
  const OffReading r = ReadOff(head, total_bytes);
  if (!r.header) return Status::Ok();
  if (Status s = CheckCounts(r.vertices, r.faces, r.vertices * kOffVertexBytes + r.faces * kOffFaceBytes,
                             total_bytes, limits, name);
      !s.ok())
    return s;
  if (r.long_line != 0) {
    return InvalidArgumentError(name + ": OFF line " + std::to_string(r.long_line) +
                                " is 4096 bytes or longer");
  }
  if (r.face_count_wraps) {
    return InvalidArgumentError(name + ": more OFF face lines without 1 to 9 indices than the " +
                                FormatNumber(double(r.faces)) + " faces declared");
  }
  return Status::Ok();
}

// Where the PLY header's "end_header" line starts. assimp 5.2.5's PLY reader looks for the
// next '\n' past the end of its buffer when a header line holds a NUL, '\r' or '\f', and reads
// on (or loops) when no line is "end_header": fuzzing found both (tests/fuzz/corpus/mesh/
// ply_*). So the header must be text lines (tabs and a '\r' before the '\n' allowed) up to a
// line "end_header" (blanks around it allowed).
Status PlyHeaderEnd(std::string_view head, const std::string& name, std::size_t* end) {
  int number = 0;
  for (std::size_t at = 0; at < head.size();) {
    const std::size_t newline = head.find('\n', at);
    if (newline == std::string_view::npos) break;
    std::string_view line = head.substr(at, newline - at);
    ++number;
    if (line.ends_with('\r')) line.remove_suffix(1);
    for (const unsigned char c : line) {
      if ((c < 0x20 && c != '\t') || c == 0x7f) {
        return InvalidArgumentError(name + ": PLY header line " + std::to_string(number) +
                                    " holds a control character");
      }
    }
    const std::size_t first = line.find_first_not_of(" \t"), last = line.find_last_not_of(" \t");
    if (first != std::string_view::npos && line.substr(first, last + 1 - first) == "end_header") {
      *end = at;
      return Status::Ok();
    }
    at = newline + 1;
  }
  return InvalidArgumentError(name + ": PLY header without an end_header line in its first " +
                              std::to_string(head.size()) + " bytes");
}

// Whether assimp's PLY reader takes `head` as PLY: its first line (after a leading line end,
// which it skips up to the next '\n') starts with "ply" in any case (PlyLoader.cpp).
bool PlyMagic(std::string_view head) {
  if (!head.empty() && (head[0] == '\r' || head[0] == '\n' || head[0] == '\0' || head[0] == '\f')) {
    const std::size_t newline = head.find('\n');
    if (newline == std::string_view::npos) return false;
    head.remove_prefix(newline + 1);
  }
  return StartsWithNoCase(head, "ply");
}

// Counts as assimp's PLY reader takes them: an element's count is the digits that start its
// third word; its properties end at the first of a type assimp does not know. Every element's
// items cost at least one byte (assimp allocates for each). One vertex element and one face or
// tristrips element at most: assimp sizes its arrays by the first and writes the items of all
// into them (a heap overflow valgrind found behind mesh_fuzz: corpus/mesh/ply_two_vertex_elements).
Status CheckPly(std::string_view head, std::uintmax_t total_bytes, const MeshLoadLimits& limits,
                const std::string& name) {
  static const std::map<std::string, double> kSizes = {
      {"char", 1},   {"int8", 1},    {"uchar", 1},  {"uint8", 1},  {"short", 2}, {"int16", 2},
      {"ushort", 2}, {"uint16", 2},  {"int", 4},    {"int32", 4},  {"uint", 4},  {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  std::size_t end = 0;
  if (Status s = PlyHeaderEnd(head, name, &end); !s.ok()) return s;
  std::istringstream lines{std::string(head.substr(0, end))};
  std::string line;
  bool ascii = true;
  double vertices = 0, faces = 0, min_bytes = 0;
  int vertex_elements = 0, face_elements = 0;
  double count = 0, item_bytes = 0;  // the current element's items and the bytes of one
  bool properties_end = false;       // a property assimp does not know ended its list
  auto close_element = [&] { min_bytes += count * std::max(1.0, item_bytes); };
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string keyword, a, b;
    words >> keyword >> a >> b;
    if (keyword == "format") {
      ascii = a == "ascii";
    } else if (keyword == "element") {
      close_element();
      count = LeadingNumber(b);
      item_bytes = 0;
      properties_end = false;
      if (a == "vertex") {
        vertices += count;
        ++vertex_elements;
      }
      if (a == "face" || a == "tristrips") {
        faces += count;
        ++face_elements;
      }
    } else if (keyword == "property" && !properties_end) {
      // A list costs at least its count; a scalar its size (2 bytes in ASCII: digit, blank).
      const auto size = kSizes.find(a == "list" ? b : a);
      if (size == kSizes.end()) {
        properties_end = true;
      } else {
        item_bytes += ascii ? 2 : size->second;
      }
    }
  }
  close_element();
  if (vertex_elements > 1 || face_elements > 1) {
    return InvalidArgumentError(name + ": PLY header with " + std::to_string(vertex_elements) +
                                " vertex and " + std::to_string(face_elements) +
                                " face elements (one of each at most)");
  }
  return CheckCounts(vertices, faces, min_bytes, total_bytes, limits, name);
}

// Whether assimp may pick the importer whose signature is `token` for `head` when the format
// hint does not decide: the token within the first 200 bytes, any case, NULs removed.
bool HasSignature(std::string_view head, std::string_view token) {
  std::string text;
  for (const char c : head.substr(0, kSignatureBytes))
    if (c != '\0') text += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text.find(token) != std::string::npos;
}

// Binary glTF (GLB, magic "glTF", both versions): little-endian uint32 version at 4, total
// length at 8, and at 12 the length of the first chunk (v2: the JSON chunk; v1: the scene
// content). assimp 5.2.5 allocates that chunk's length plus one before reading it, whatever the
// file's size (found by mesh_fuzz: 1,992 bytes declaring a 1.7 GB JSON chunk).
Status CheckGlb(std::string_view head, std::uintmax_t total_bytes, const std::string& name) {
  if (head.size() < 20) return Status::Ok();  // assimp refuses a header it cannot read
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(head[at + i]);
    return v;
  };
  const std::uint32_t declared = u32(8), chunk = u32(12);
  if (declared > total_bytes)
    return InvalidArgumentError(name + ": binary glTF header declares " + std::to_string(declared) +
                                " bytes, more than its " + std::to_string(total_bytes));
  if (chunk > total_bytes - 20)
    return InvalidArgumentError(name + ": binary glTF chunk of " + std::to_string(chunk) +
                                " bytes is longer than the " + std::to_string(total_bytes) +
                                "-byte file");
  return Status::Ok();
}

}  // namespace

bool CheckNeedsWholeFile(std::string_view head, std::string_view format) {
  return format == "off" || StartsWithNoCase(head, "off");
}

Status CheckDeclaredCounts(std::string_view head, std::uintmax_t total_bytes,
                           const MeshLoadLimits& limits, std::string_view format,
                           const std::string& name) {
  // OFF: the hint, or assimp's signature (the first 3 bytes are "off" in any case).
  if (CheckNeedsWholeFile(head, format)) {
    if (Status s = CheckOff(head, total_bytes, limits, name); !s.ok()) return s;
  }
  // GLB by its magic, whatever the hint: assimp picks its glTF importers by it.
  if (head.substr(0, 4) == "glTF")
    if (Status s = CheckGlb(head, total_bytes, name); !s.ok()) return s;
  if (format == "ply" || HasSignature(head, "ply")) {
    if (PlyMagic(head)) return CheckPly(head, total_bytes, limits, name);
    if (format == "ply")
      return InvalidArgumentError(name + ": not a PLY file (its first line does not start with \"ply\")");
  }
  return Status::Ok();
}

}  // namespace mpm
