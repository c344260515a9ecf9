#include "export/obj_writer.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

namespace mpm {
namespace {

// The longest text PutFloat writes: "-0.00000123456789" (the exponent form is at most
// "-1.17549435e-38").
constexpr std::size_t kMaxFloat = 17;
// The longest v or vn line: "vn " and three floats, two spaces and "\n".
constexpr std::size_t kMaxVertexLine = 3 + 3 * kMaxFloat + 3;

char* Put(char* p, std::string_view text) {
  std::memcpy(p, text.data(), text.size());
  return p + text.size();
}

// The shortest text that reads back as `x`: without an exponent from 1e-6 to 1e7 (see the
// header), std::to_chars's shorter choice outside.
char* PutFloat(char* p, float x) {
  const float a = std::abs(x);
  return a < 1e7f && (a >= 1e-6f || a == 0)
             ? std::to_chars(p, p + kMaxFloat, x, std::chars_format::fixed).ptr
             : std::to_chars(p, p + kMaxFloat, x).ptr;
}

// `tag` (with its space), then x y z and "\n". The caller leaves kMaxVertexLine bytes free.
char* PutVector(char* p, std::string_view tag, const Eigen::Vector3f& v) {
  p = Put(p, tag);
  for (int c = 0; c < 3; ++c) {
    p = PutFloat(p, v[c]);
    *p++ = c < 2 ? ' ' : '\n';
  }
  return p;
}

std::size_t Digits(std::uint64_t n) {
  std::size_t digits = 1;
  while (n >= 10) n /= 10, ++digits;
  return digits;
}

}  // namespace

void WriteObj(std::span<const Eigen::Vector3f> vertices, std::span<const Eigen::Vector3f> normals,
              std::span<const std::array<std::uint32_t, 3>> triangles, std::string_view object,
              std::string_view material, std::string* bytes) {
  // number[v]: vertex v's 1-based index in the file, 0 when no triangle uses it.
  std::vector<std::uint32_t> number(triangles.empty() ? 0 : vertices.size(), 0);
  for (const auto& t : triangles)
    for (std::uint32_t v : t) number[v] = 1;
  std::uint32_t used = 0;
  for (std::uint32_t& n : number)
    if (n != 0) n = ++used;

  const std::string comment =
      triangles.empty() ? std::string("# mpm-service: object without a surface in this frame\n")
                        : "# mpm-service mesh: " + std::to_string(used) + " vertices, " +
                              std::to_string(triangles.size()) + " triangles\n";
  const std::string names = "g " + std::string(object) + "\nusemtl " + std::string(material) + "\n";
  // "f " and three corners "a//a" with two spaces between them and "\n".
  const std::size_t max_face = 2 + 3 * (2 * Digits(used) + 2) + 2 + 1;
  bytes->resize(comment.size() + 2 * used * kMaxVertexLine + names.size() +
                triangles.size() * max_face);
  char* const begin = bytes->data();
  char* p = Put(begin, comment);
  for (std::size_t v = 0; v < number.size(); ++v)
    if (number[v] != 0) p = PutVector(p, "v ", vertices[v]);
  for (std::size_t v = 0; v < number.size(); ++v)
    if (number[v] != 0) p = PutVector(p, "vn ", normals[v]);
  p = Put(p, names);
  for (const auto& t : triangles) {
    *p++ = 'f';
    for (std::uint32_t v : t) {
      *p++ = ' ';
      char* const index = p;
      p = std::to_chars(p, p + 10, number[v]).ptr;
      const std::size_t length = p - index;
      *p++ = '/';
      *p++ = '/';
      std::memcpy(p, index, length);
      p += length;
    }
    *p++ = '\n';
  }
  bytes->resize(p - begin);
}

}  // namespace mpm
