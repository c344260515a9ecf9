#include "geometry/off_reading.h"

#include <algorithm>

namespace mpm {
namespace {

// assimp's line buffer (ParsingUtils.h GetNextLine, char[4096]).
constexpr std::size_t kLineBytes = 4096;

bool IsLineEnd(char c) { return c == '\r' || c == '\n' || c == '\0' || c == '\f'; }

// A cursor over text that ends in a NUL, as assimp's buffer does (TextFileToBuffer).
struct Cursor {
  std::string_view text;
  std::size_t i = 0;
  char at(std::size_t k) const { return k < text.size() ? text[k] : '\0'; }
  char here() const { return at(i); }
  std::size_t end() const { return text.size() + 1; }

  void Blanks() {
    while (here() == ' ' || here() == '\t' || here() == '\r' || here() == '\n') ++i;
  }
  // OFFLoader.cpp NextToken: blanks, line ends and '#' lines.
  void NextToken() {
    Blanks();
    while (i < end() && (here() == '#' || here() == '\n' || here() == '\r')) {
      while (here() != '\r' && here() != '\n' && here() != '\0') ++i;
      while (here() == '\r' || here() == '\n') ++i;
      Blanks();
    }
  }
  // strtoul10: the digits here, as declared (double) and as assimp keeps them (32 bits).
  double Number(std::uint32_t* wrapped) {
    double declared = 0;
    std::uint32_t w = 0;
    for (; here() >= '0' && here() <= '9'; ++i) {
      declared = declared * 10 + (here() - '0');
      w = w * 10 + std::uint32_t(here() - '0');
    }
    if (wrapped != nullptr) *wrapped = w;
    return declared;
  }
  // GetNextLine: false at the end; *too_long when the line fills assimp's buffer.
  bool NextLine(std::size_t* start, bool* too_long) {
    if (here() == '\0') return false;
    *start = i;
    while (!IsLineEnd(here())) ++i;
    *too_long = i - *start >= kLineBytes;
    while (IsLineEnd(here()) && here() != '\0') ++i;
    return true;
  }
};

}  // namespace

OffReading ReadOff(std::string_view text, std::uintmax_t total_bytes) {
  OffReading r;
  if (total_bytes < 8) return r;  // BaseImporter::ConvertToUTF8: "File is too small"
  Cursor c{text};
  c.NextToken();
  if (c.i + 2 < c.end() && c.here() == 'S' && c.at(c.i + 1) == 'T') c.i += 2;
  if (c.i + 1 < c.end() && c.here() == 'C') ++c.i;
  if (c.i + 1 < c.end() && c.here() == 'N') ++c.i;
  if (c.i + 1 < c.end() && c.here() == '4') ++c.i;
  const bool dimension = c.i + 1 < c.end() && c.here() == 'n';
  if (dimension) ++c.i;
  if (c.i + 3 < c.end() && c.here() == 'O' && c.at(c.i + 1) == 'F' && c.at(c.i + 2) == 'F') {
    c.i += 3;
    c.NextToken();
  } else {
    c.NextToken();
    if (c.i + 1 >= c.end() || c.here() < '0' || c.here() > '9') return r;  // "Header is invalid"
  }
  if (dimension) {
    std::uint32_t dims = 0;
    c.Number(&dims);
    c.NextToken();
    if (dims > 3) return r;
  }
  std::uint32_t vertices = 0, faces = 0;
  c.NextToken();
  r.vertices = c.Number(&vertices);
  c.NextToken();
  r.faces = c.Number(&faces);
  c.NextToken();
  c.Number(nullptr);  // the edge count
  c.NextToken();
  if (vertices == 0 || faces == 0) return r;
  r.header = true;

  // The body: vertex lines, then face lines (a face line's first number: its index count).
  std::size_t line = 0, start = 0;
  bool too_long = false;
  auto next = [&] {
    if (!c.NextLine(&start, &too_long)) return false;
    ++line;
    if (too_long && r.long_line == 0) r.long_line = line;
    return true;
  };
  for (std::uint32_t v = 0; v < vertices && next(); ++v) {
  }
  std::int64_t face_count = faces;
  for (std::uint32_t f = 0; f < faces && next();) {
    Cursor face{text.substr(start, std::min(c.i, text.size()) - start)};
    while (face.here() == ' ' || face.here() == '\t') ++face.i;
    std::uint32_t indices = 0;
    face.Number(&indices);
    if (indices == 0 || indices > 9) {
      if (--face_count < 0) {
        r.face_count_wraps = true;
        break;
      }
      continue;
    }
    ++f;
  }
  return r;
}

}  // namespace mpm
