// Declared OFF / PLY counts checked before assimp allocates for them; PLY headers must end.
#include "geometry/mesh_header_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using ::testing::HasSubstr;

const std::string kCubeOff =
    "OFF\n# a cube\n8 6 0\n"
    "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
    "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";

TEST(CheckDeclaredCountsTest, PlausibleHeadersPass) {
  EXPECT_TRUE(CheckDeclaredCounts(kCubeOff, kCubeOff.size(), {}, "off", "cube.off").ok());
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
      "property float y\nproperty float z\nelement face 6\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  EXPECT_TRUE(CheckDeclaredCounts(ply, ply.size() + 8 * 12 + 6 * 17, {}, "ply", "cube.ply").ok());
  // Other formats and unreadable headers are left to assimp.
  EXPECT_TRUE(CheckDeclaredCounts("v 0 0 0\n", 8, {}, "obj", "a.obj").ok());
  EXPECT_TRUE(CheckDeclaredCounts("OFF\nBINARY\n", 11, {}, "off", "b.off").ok());
  EXPECT_TRUE(CheckDeclaredCounts("", 0, {}, "", "empty").ok());
}

TEST(CheckDeclaredCountsTest, CountsTooLargeForTheFileAreInvalid) {
  // assimp's invalid/OutOfMemory.off: 353,535,235,358 vertices in 309 bytes.
  const std::string off = "OFF\n353535235358 6 0\n-0.5 -0.5 0.5\n";
  const Status s = CheckDeclaredCounts(off, 309, {}, "off", "OutOfMemory.off");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(),
            "OutOfMemory.off declares 353535235358 vertices and 6 faces, more than its 309 "
            "bytes can hold");
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n";
  EXPECT_EQ(CheckDeclaredCounts(ply, 1000, {}, "ply", "big.ply").code(), StatusCode::kInvalidArgument);
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/off_*, ply_*): headers that assimp 5.2.5 reads
// as huge counts but the check did not recognise, so 20-odd bytes made assimp allocate 4.8 GB.
TEST(CheckDeclaredCountsTest, CountsAreReadAsAssimpReadsThem) {
  auto code = [](std::string_view text, std::string_view format) {
    return CheckDeclaredCounts(text, text.size(), {}, format, "m").code();
  };
  constexpr StatusCode kInvalid = StatusCode::kInvalidArgument;
  // OFF: counts right after "OFF", no "OFF" at all, prefixes, the signature without a hint.
  EXPECT_EQ(code("OFF400000000 1 0\n1 2 3\n", "off"), kInvalid);
  EXPECT_EQ(code("500000000 1 0\n1 2 3\n", "off"), kInvalid);
  EXPECT_EQ(code("\n# c\nSTCN4nOFF 3 500000000 1 0\n", "off"), kInvalid);
  EXPECT_EQ(code("\xEF\xBB\xBFOFF 500000000 1 0\n1 2 3\n", "off"), kInvalid);
  EXPECT_EQ(code("OFF 500000000 1 0\n1 2 3\n", ""), kInvalid);
  EXPECT_TRUE(CheckDeclaredCounts("oFf 500000000 1 0\n", 18, {}, "", "m").ok());  // assimp: invalid
  // What assimp refuses itself passes: a "4" prefix takes the first digit, a zero count.
  EXPECT_TRUE(CheckDeclaredCounts("400000000 1 0\n", 14, {}, "off", "m").ok());
  EXPECT_TRUE(CheckDeclaredCounts("OFF 500000000 0 0\n", 18, {}, "off", "m").ok());
  // PLY: any case, a count with trailing junk, a property type that ends the list early.
  EXPECT_EQ(code("PLY\nformat ascii 1.0\nelement vertex 400000000\nproperty float x\nend_header\n", ""),
            kInvalid);
  EXPECT_EQ(code("ply\nformat ascii 1.0\nelement vertex 400000000x\nproperty float x\nend_header\n",
                 "ply"),
            kInvalid);
  EXPECT_EQ(code("ply\nformat ascii 1.0\nelement vertex 400000000\nproperty foo x\nend_header\n",
                 "ply"),
            kInvalid);
  const Status s = CheckDeclaredCounts("v 0 0 0\n", 8, {}, "ply", "m");
  EXPECT_EQ(s.message(), "m: not a PLY file (its first line does not start with \"ply\")");
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/off_face_count_wraps): assimp counts its faces
// down for every face line without 1 to 9 indices and, below zero, reads far past its faces
// (SEGV); a line of 4096 bytes or more overflows its line buffer by one byte.
TEST(CheckDeclaredCountsTest, OffBodiesAssimpMisreadsAreInvalid) {
  const std::string wraps = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nx\nx\n3 0 1 2\n";
  Status s = CheckDeclaredCounts(wraps, wraps.size(), {}, "off", "w.off");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "w.off: more OFF face lines without 1 to 9 indices than the 1 faces declared");
  const std::string one_skipped = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nx\n3 0 1 2\n";
  EXPECT_TRUE(CheckDeclaredCounts(one_skipped, one_skipped.size(), {}, "off", "o.off").ok());
  const std::string long_line = "OFF\n3 1 0\n0 0 0" + std::string(5000, ' ') + "\n1 0 0\n0 1 0\n3 0 1 2\n";
  s = CheckDeclaredCounts(long_line, long_line.size(), {}, "off", "l.off");
  EXPECT_EQ(s.message(), "l.off: OFF line 1 is 4096 bytes or longer");
  EXPECT_TRUE(CheckNeedsWholeFile("OFF\n", "") && CheckNeedsWholeFile("v 0 0 0\n", "off"));
  EXPECT_FALSE(CheckNeedsWholeFile("ply\n", "ply"));
}

// Found by valgrind over mesh_fuzz's corpus (corpus/mesh/ply_two_vertex_elements): assimp
// sizes its vertex array by the first vertex element and writes the second's into it.
TEST(CheckDeclaredCountsTest, PlyWithTwoVertexOrFaceElementsIsInvalid) {
  const std::string two = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                          "element vertex 2\nproperty float x\nend_header\n0\n0\n0\n";
  Status s = CheckDeclaredCounts(two, two.size(), {}, "ply", "t.ply");
  EXPECT_EQ(s.message(), "t.ply: PLY header with 2 vertex and 0 face elements (one of each at most)");
  const std::string strips = "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\n"
                             "element tristrips 1\nproperty list uchar int i\nend_header\n1 0\n1 0\n";
  s = CheckDeclaredCounts(strips, strips.size(), {}, "ply", "s.ply");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
}

TEST(CheckDeclaredCountsTest, PlyHeadersMustBeTextLinesUpToEndHeader) {
  const std::string open = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n";
  Status s = CheckDeclaredCounts(open, open.size(), {}, "ply", "open.ply");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "open.ply: PLY header without an end_header line in its first 55 bytes");
  constexpr char kNul[] = "ply\nformat ascii 1.0\ncomment a\0b\nend_header\n";
  s = CheckDeclaredCounts(std::string_view(kNul, sizeof kNul - 1), sizeof kNul - 1, {}, "ply", "nul.ply");
  EXPECT_EQ(s.message(), "nul.ply: PLY header line 3 holds a control character");
  // CRLF lines and blanks around end_header are fine; what follows the header is not looked at.
  constexpr char kCrlf[] = "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 0\r\n"
                           "property float x\r\n end_header \t\r\n\0\r\x01";
  const std::string_view crlf(kCrlf, sizeof kCrlf - 1);
  EXPECT_TRUE(CheckDeclaredCounts(crlf, crlf.size(), {}, "ply", "crlf.ply").ok());
}

TEST(CheckDeclaredCountsTest, CountsOverTheLimitsAreExhausted) {
  MeshLoadLimits limits;
  limits.max_vertices = 7;
  Status s = CheckDeclaredCounts(kCubeOff, kCubeOff.size(), limits, "off", "cube.off");
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("8 vertices, over the limit max_vertices = 7"));
  limits = {};
  limits.max_triangles = 5;
  s = CheckDeclaredCounts(kCubeOff, kCubeOff.size(), limits, "off", "cube.off");
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("6 faces, over the limit max_triangles = 5"));
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

// Found by tests/fuzz/mesh_fuzz in CI (corpus/mesh/glb_chunk_longer_than_file): a 1,992-byte
// GLB whose JSON chunk declares 1,768,514,419 bytes made assimp allocate them.
TEST(CheckDeclaredCountsTest, GlbChunksLongerThanTheFileAreInvalid) {
  auto glb = [](std::uint32_t total, std::uint32_t chunk) {
    std::string h = "glTF";
    for (std::uint32_t v : {2u, total, chunk}) h.append(reinterpret_cast<const char*>(&v), 4);
    return h + "JSON{}";
  };
  EXPECT_TRUE(CheckDeclaredCounts(glb(26, 2), 26, {}, "glb", "ok.glb").ok());
  Status s = CheckDeclaredCounts(glb(26, 1768514419), 26, {}, "glb", "big.glb");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "big.glb: binary glTF chunk of 1768514419 bytes is longer than the 26-byte file");
  s = CheckDeclaredCounts(glb(1627391852, 2), 26, {}, "", "any hint");
  EXPECT_THAT(s.message(), HasSubstr("binary glTF header declares 1627391852 bytes, more than its 26"));
}

}  // namespace
}  // namespace mpm
