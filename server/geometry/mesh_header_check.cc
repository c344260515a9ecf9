#include "geometry/mesh_header_check.h"

#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

namespace mpm {
namespace {

constexpr double kOffVertexBytes = 6, kOffFaceBytes = 4;

// Whitespace-separated tokens of `text`, '#' comments removed (OFF).
std::vector<std::string> Tokens(std::string_view text, std::size_t max_tokens) {
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (i < text.size() && tokens.size() < max_tokens) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      ++i;
    } else {
      const std::size_t start = i;
      while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r' &&
             text[i] != '\n' && text[i] != '#')
        ++i;
      tokens.emplace_back(text.substr(start, i - start));
    }
  }
  return tokens;
}

// A non-negative decimal integer; false if `s` is not one. Saturates to a huge double.
bool Count(const std::string& s, double* value) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return false;
  *value = std::strtod(s.c_str(), nullptr);
  return true;
}

std::string Integer(double v) {
  std::ostringstream out;
  out.precision(0);
  out << std::fixed << v;
  return out.str();
}

Status CheckCounts(double vertices, double faces, double min_bytes, std::uintmax_t total_bytes,
                   const MeshLoadLimits& limits, const std::string& name) {
  if (min_bytes > double(total_bytes)) {
    return InvalidArgumentError(name + " declares " + Integer(vertices) + " vertices and " +
                                Integer(faces) + " faces, more than its " +
                                std::to_string(total_bytes) + " bytes can hold");
  }
  if (vertices > double(limits.max_vertices)) {
    return {StatusCode::kResourceExhausted,
            name + " has " + Integer(vertices) +
                " vertices, over the limit max_vertices = " + std::to_string(limits.max_vertices)};
  }
  if (faces > double(limits.max_triangles)) {
    return {StatusCode::kResourceExhausted,
            name + " has " + Integer(faces) +
                " faces, over the limit max_triangles = " + std::to_string(limits.max_triangles)};
  }
  return Status::Ok();
}

Status CheckOff(std::string_view head, std::uintmax_t total_bytes, const MeshLoadLimits& limits,
                const std::string& name) {
  const std::vector<std::string> t = Tokens(head, 4);
  // nOFF has the dimension before the counts.
  const std::size_t first = t[0].find('n') != std::string::npos ? 2 : 1;
  double vertices = 0, faces = 0;
  if (t.size() < first + 2 || !Count(t[first], &vertices) || !Count(t[first + 1], &faces))
    return Status::Ok();
  return CheckCounts(vertices, faces, vertices * kOffVertexBytes + faces * kOffFaceBytes,
                     total_bytes, limits, name);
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
  double count = 0;  // items of the current element
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string keyword, a, b;
    words >> keyword >> a >> b;
    if (keyword == "format") {
      ascii = a == "ascii";
    } else if (keyword == "element") {
      if (!Count(b, &count)) return Status::Ok();
      if (a == "vertex") vertices = count;
      if (a == "face") faces = count;
    } else if (keyword == "property") {
      // A list costs at least its count; a scalar its size (2 bytes in ASCII: digit, blank).
      const auto size = kSizes.find(a == "list" ? b : a);
      if (size == kSizes.end()) return Status::Ok();
      min_bytes += count * (ascii ? 2 : size->second);
    }
  }
  return CheckCounts(vertices, faces, min_bytes, total_bytes, limits, name);
}

}  // namespace

Status CheckDeclaredCounts(std::string_view head, std::uintmax_t total_bytes,
                           const MeshLoadLimits& limits, const std::string& name) {
  const std::vector<std::string> first = Tokens(head.substr(0, 256), 1);
  if (first.empty()) return Status::Ok();
  const std::string& magic = first[0];
  if (magic.size() >= 3 && magic.size() <= 6 && magic.compare(magic.size() - 3, 3, "OFF") == 0)
    return CheckOff(head, total_bytes, limits, name);
  if (magic == "ply") return CheckPly(head, total_bytes, limits, name);
  return Status::Ok();
}

}  // namespace mpm
