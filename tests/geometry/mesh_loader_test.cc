// LoadMeshFile / LoadMeshBytes over real files in several formats, the seed meshes, broken
// files, limits, and bytes-versus-file equality.
#include "geometry/mesh_loader.h"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_meshes.h"
#include "support/test_files.h"

namespace mpm {
namespace {

using test::Base64;
using test::ReadBytes;

using ::testing::HasSubstr;

// The assimp model at `relative`, skipping the test when the models are not installed.
#define ASSIMP_MODEL(relative)                                                       \
  [] {                                                                               \
    return testing::AssimpModels().empty() ? std::string()                           \
                                           : testing::AssimpModels() + "/" relative; \
  }()
#define SKIP_WITHOUT_ASSIMP_MODELS()                                             \
  if (testing::AssimpModels().empty())                                           \
  GTEST_SKIP() << "assimp test models not installed (/usr/share/assimp/models; " \
                  "Debian package assimp-testmodels)"

struct Loaded {
  Status status;
  TriMesh mesh;
  std::vector<std::string> warnings;
};

Loaded LoadFile(const std::string& path, const MeshLoadLimits& limits = {}) {
  Loaded l;
  l.status = LoadMeshFile(path, limits, &l.mesh, &l.warnings);
  return l;
}

Loaded LoadBytes(const std::string& bytes, const std::string& hint,
                 const MeshLoadLimits& limits = {}) {
  Loaded l;
  l.status = LoadMeshBytes(bytes, hint, limits, &l.mesh, &l.warnings);
  return l;
}

void ExpectSameMesh(const TriMesh& a, const TriMesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t v = 0; v < a.vertices.size(); ++v) ASSERT_EQ(a.vertices[v], b.vertices[v]) << v;
  for (std::size_t t = 0; t < a.triangles.size(); ++t)
    ASSERT_EQ(a.triangles[t], b.triangles[t]) << t;
}

// --- the seed meshes: one TriMesh vertex per OBJ `v` statement, in file order ---

struct ObjFile {
  std::vector<Vec3d> v;
  std::vector<Eigen::Vector3i> f;
};

// A plain reader for triangle-only OBJ files with `v x y z` and `f a b c` lines.
ObjFile ReadPlainObj(const std::string& path) {
  ObjFile obj;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      std::string x, y, z;
      s >> x >> y >> z;
      obj.v.emplace_back(std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr),
                         std::strtod(z.c_str(), nullptr));
    } else if (tag == "f") {
      int a, b, c;
      s >> a >> b >> c;
      obj.f.emplace_back(a - 1, b - 1, c - 1);
    }
  }
  return obj;
}

TEST(LoadMeshFileTest, SeedMeshesKeepEveryObjVertexInFileOrder) {
  const std::string dir = testing::SeedMeshDir();
  if (dir.empty())
    GTEST_SKIP() << "seed meshes not found (set MPM_MESH_DIR to the folder with bunny.obj, "
                    "spot.obj, armadillo.obj; default /work/shared/meshes)";
  const struct {
    const char* name;
    std::size_t vertices, triangles;
  } kSeed[] = {{"bunny", 35947, 69451}, {"spot", 2930, 5856}, {"armadillo", 2502, 5000}};
  for (const auto& seed : kSeed) {
    SCOPED_TRACE(seed.name);
    const std::string path = dir + "/" + seed.name + ".obj";
    const Loaded l = LoadFile(path);
    ASSERT_TRUE(l.status.ok()) << l.status.ToString();
    EXPECT_TRUE(l.warnings.empty());
    EXPECT_EQ(l.mesh.vertices.size(), seed.vertices);
    EXPECT_EQ(l.mesh.triangles.size(), seed.triangles);
    // Same positions and faces as the file, in the file's order (bunny.obj has 1,113
    // vertices that no face uses; they stay).
    const ObjFile obj = ReadPlainObj(path);
    ASSERT_EQ(obj.v.size(), seed.vertices);
    ExpectSameMesh(l.mesh, TriMesh{obj.v, obj.f});
  }
}

TEST(LoadMeshFileTest, SeedMeshesAreClosedExceptTheBunny) {
  const std::string dir = testing::SeedMeshDir();
  if (dir.empty()) GTEST_SKIP() << "seed meshes not found (set MPM_MESH_DIR)";
  for (const char* name : {"spot", "armadillo"}) {
    const Loaded l = LoadFile(dir + "/" + name + ".obj");
    ASSERT_TRUE(l.status.ok()) << l.status.ToString();
    const MeshCheck c = CheckMesh(l.mesh);
    EXPECT_TRUE(c.closed()) << name;
    EXPECT_GT(c.signed_volume, 0) << name;
  }
  // The Stanford bunny has holes in its base: 223 boundary edges of 104,288.
  const Loaded l = LoadFile(dir + "/bunny.obj");
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  const MeshCheck c = CheckMesh(l.mesh);
  EXPECT_EQ(c.boundary_edges, 223u);
  EXPECT_EQ(c.edges, 104288u);
  EXPECT_EQ(c.non_manifold_edges, 0u);
}

// --- real files in several formats ---

TEST(LoadMeshFileTest, UnitCubesInEveryFormatAreClosedEightVerticesTwelveTriangles) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  // Each holds the unit cube, though with per-face normals / texture coordinates (glTF, FBX)
  // or several materials; the loader merges by position.
  for (const std::string relative :
       {"OBJ/box.obj", "OBJ/cube_usemtl.obj", "OBJ/cube_with_vertexcolors.obj", "PLY/cube.ply",
        "PLY/cube_binary.ply", "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
        "glTF2/BoxTextured-glTF/BoxTextured.gltf", "FBX/phong_cube.fbx",
        "FBX/boxWithCompressedCTypeArray.FBX"}) {
    SCOPED_TRACE(relative);
    const Loaded l = LoadFile(testing::AssimpModels() + "/" + relative);
    ASSERT_TRUE(l.status.ok()) << l.status.ToString();
    const MeshCheck c = CheckMesh(l.mesh);
    EXPECT_EQ(c.vertices, 8u);
    EXPECT_EQ(c.triangles, 12u);
    EXPECT_TRUE(c.closed());
    EXPECT_EQ(c.degenerate_triangles, 0u);
    EXPECT_NEAR(c.signed_volume, 1.0, 1e-6);
    EXPECT_NEAR(c.area, 6.0, 1e-6);
    EXPECT_NEAR(c.bounds.sizes().maxCoeff(), 1.0, 1e-6);
  }
}

TEST(LoadMeshFileTest, LargerModelsHavePlausibleCounts) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const struct {
    const char* relative;
    std::size_t vertices, triangles;
  } kModels[] = {
      // The same spider in three formats; 56 of its triangles have zero area.
      {"STL/Spider_binary.stl", 722, 1368},
      {"STL/Spider_ascii.stl", 722, 1368},
      {"FBX/spider.fbx", 722, 1368},
      {"OBJ/spider.obj", 762, 1368},  // the OBJ keeps its 40 duplicate-position `v` lines
      {"PLY/Wuson.ply", 2117, 3732},
      {"STL/Wuson.stl", 2117, 3732},
      {"OBJ/WusonOBJ.obj", 2117, 3732},
      {"STL/triangle.stl", 3, 1},
      {"glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 60030, 121496},
  };
  for (const auto& m : kModels) {
    SCOPED_TRACE(m.relative);
    const Loaded l = LoadFile(testing::AssimpModels() + "/" + m.relative);
    ASSERT_TRUE(l.status.ok()) << l.status.ToString();
    EXPECT_EQ(l.mesh.vertices.size(), m.vertices);
    EXPECT_EQ(l.mesh.triangles.size(), m.triangles);
  }
}

TEST(LoadMeshFileTest, SeparateMeshesMergeWithTheirNodeTransforms) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  // Two boxes in two nodes: 16 vertices, 24 triangles, each box closed.
  const Loaded l = LoadFile(testing::AssimpModels() + "/glTF/TwoBoxes/TwoBoxes.gltf");
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  const MeshCheck c = CheckMesh(l.mesh);
  EXPECT_EQ(c.vertices, 16u);
  EXPECT_EQ(c.triangles, 24u);
  EXPECT_TRUE(c.closed());
  EXPECT_GT(c.signed_volume, 1.0);
}

TEST(LoadMeshFileTest, PointsAndLinesAreDroppedWithAWarning) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::string mixed = testing::AssimpModels() + "/OBJ/testmixed.obj";
  const Loaded l = LoadFile(mixed);
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  EXPECT_EQ(l.mesh.triangles.size(), 12u);
  ASSERT_EQ(l.warnings.size(), 1u);
  EXPECT_THAT(l.warnings[0], HasSubstr("dropped 24 points and 18 line segments"));

  for (const std::string relative :
       {"OBJ/testpoints.obj", "OBJ/testline.obj", "PLY/points.ply", "OBJ/point_cloud.obj"}) {
    SCOPED_TRACE(relative);
    const std::string path = testing::AssimpModels() + "/" + relative;
    const Loaded none = LoadFile(path);
    EXPECT_EQ(none.status.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(none.status.message(), path + " contains no triangles");
    EXPECT_TRUE(none.mesh.vertices.empty());
    ASSERT_EQ(none.warnings.size(), 1u);
    EXPECT_THAT(none.warnings[0], HasSubstr("dropped"));
  }
}

// --- errors ---

TEST(LoadMeshFileTest, MissingFileIsNotFound) {
  const std::string path = "/nonexistent/dir/missing_mesh.obj";
  const Loaded l = LoadFile(path);
  EXPECT_EQ(l.status.code(), StatusCode::kNotFound);
  EXPECT_THAT(l.status.message(), HasSubstr(path));
}

TEST(LoadMeshFileTest, DirectoryIsInvalid) {
  const Loaded l = LoadFile("/tmp");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("/tmp"));
}

TEST(LoadMeshFileTest, EveryInvalidModelReturnsAStatusNamingTheFile) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::filesystem::path dir = testing::AssimpModels() + "/invalid";
  int files = 0, failures = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    const Loaded l = LoadFile(path);  // must return, whatever the file holds
    ++files;
    if (l.status.ok()) {
      EXPECT_FALSE(l.mesh.triangles.empty());  // malformed2.obj: only a missing material
      continue;
    }
    ++failures;
    EXPECT_NE(l.status.code(), StatusCode::kNotFound);
    EXPECT_THAT(l.status.message(), HasSubstr(path));
    EXPECT_TRUE(l.mesh.vertices.empty() && l.mesh.triangles.empty());
  }
  EXPECT_GE(files, 15);
  EXPECT_GE(failures, 14);
}

TEST(LoadMeshFileTest, HugeDeclaredCountsAreRefusedBeforeImport) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  // assimp alone allocates about 15 GB for this 309-byte file.
  const std::string path = testing::AssimpModels() + "/invalid/OutOfMemory.off";
  const Loaded l = LoadFile(path);
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr(path + " declares 353535235358 vertices"));
  const Loaded bytes = LoadBytes(ReadBytes(path), "off");
  EXPECT_EQ(bytes.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bytes.status.message(), HasSubstr("declares 353535235358 vertices"));
}

TEST(LoadMeshFileTest, AssimpErrorsCarryAssimpsMessage) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::string path = testing::AssimpModels() + "/invalid/malformed.obj";
  const Loaded l = LoadFile(path);
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("cannot import " + path + ": "));
  EXPECT_GT(l.status.message().size(), ("cannot import " + path + ": ").size());
}

TEST(LoadMeshFileTest, NonFiniteCoordinatesAreInvalid) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::string path =
      testing::AssimpModels() + "/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb";
  const Loaded l = LoadFile(path);
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("non-finite"));
  EXPECT_THAT(l.status.message(), HasSubstr(path));

  const Loaded obj = LoadBytes("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n", "obj");
  EXPECT_EQ(obj.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(obj.status.message(), HasSubstr("non-finite"));
}

TEST(LoadMeshFileTest, LimitsNameTheFieldAndTheCount) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::string path = testing::AssimpModels() + "/PLY/cube.ply";
  MeshLoadLimits limits;
  limits.max_vertices = 7;
  Loaded l = LoadFile(path, limits);
  EXPECT_EQ(l.status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(l.status.message(), HasSubstr("8 vertices, over the limit max_vertices = 7"));
  EXPECT_TRUE(l.mesh.vertices.empty());

  limits = {};
  limits.max_triangles = 11;
  l = LoadFile(path, limits);
  EXPECT_EQ(l.status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(l.status.message(), HasSubstr("12 triangles, over the limit max_triangles = 11"));

  limits = {};
  limits.max_bytes = 100;
  l = LoadFile(path, limits);
  EXPECT_EQ(l.status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(l.status.message(), HasSubstr("over the limit max_bytes = 100"));
  l = LoadBytes(ReadBytes(path), "ply", limits);
  EXPECT_EQ(l.status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(l.status.message(), HasSubstr("over the limit max_bytes = 100"));

  // OBJ: the file's `v` statements count, used or not.
  limits = {};
  limits.max_vertices = 3;
  l = LoadBytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\n", "obj", limits);
  EXPECT_EQ(l.status.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(l.status.message(), HasSubstr("4 vertices, over the limit max_vertices = 3"));
}

// --- bytes ---

TEST(LoadMeshBytesTest, SameMeshAsFromTheFile) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  std::vector<std::pair<std::string, std::string>> files = {
      {testing::AssimpModels() + "/OBJ/box.obj", "obj"},
      {testing::AssimpModels() + "/OBJ/spider.obj", "OBJ"},
      {testing::AssimpModels() + "/PLY/cube_binary.ply", "ply"},
      {testing::AssimpModels() + "/STL/Spider_binary.stl", ".stl"},
      {testing::AssimpModels() + "/FBX/spider.fbx", "fbx"},
  };
  if (const std::string seed = testing::SeedMeshDir(); !seed.empty())
    files.emplace_back(seed + "/bunny.obj", "obj");
  for (const auto& [path, hint] : files) {
    SCOPED_TRACE(path);
    const Loaded from_file = LoadFile(path);
    ASSERT_TRUE(from_file.status.ok()) << from_file.status.ToString();
    const Loaded from_bytes = LoadBytes(ReadBytes(path), hint);
    ASSERT_TRUE(from_bytes.status.ok()) << from_bytes.status.ToString();
    ExpectSameMesh(from_file.mesh, from_bytes.mesh);
  }
}

// A binary STL of the unit cube: 12 facets, each with its own three corners.
std::string BinaryStlCube() {
  const TriMesh cube = testing::Box();
  std::string bytes(80, ' ');
  const std::uint32_t count = 12;
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const Eigen::Vector3i& t : cube.triangles) {
    float facet[12] = {0};
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) facet[3 + 3 * c + a] = float(cube.vertices[t(c)](a));
    bytes.append(reinterpret_cast<const char*>(facet), sizeof(facet));
    bytes.append(2, '\0');
  }
  return bytes;
}

TEST(LoadMeshBytesTest, StlFacetCornersAreWeldedIntoAClosedCube) {
  const Loaded l = LoadBytes(BinaryStlCube(), "stl");
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  const MeshCheck c = CheckMesh(l.mesh);
  EXPECT_EQ(c.vertices, 8u);
  EXPECT_EQ(c.triangles, 12u);
  EXPECT_TRUE(c.closed());
  EXPECT_DOUBLE_EQ(c.signed_volume, 1.0);
}

TEST(LoadMeshFileTest, NodeTransformsAreAppliedToEachInstance) {
  // One triangle (0,0,0) (1,0,0) (0,1,0) used by two nodes: translated by (10, 0, 0), and
  // scaled by 2.
  std::string buffer;
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint16_t indices[3] = {0, 1, 2};
  buffer.append(reinterpret_cast<const char*>(positions), sizeof(positions));
  buffer.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  const std::string gltf = R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0, "translation": [10, 0, 0]}, {"mesh": 0, "scale": [2, 2, 2]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": 42, "uri": "data:application/octet-stream;base64,)" +
                           Base64(buffer) + R"("}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]
  })";
  // glTF is read from files only (kMeshBytesFormats): the same bytes as a file.
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / ("two_nodes_" + std::to_string(getpid()) + ".gltf");
  std::ofstream(path, std::ios::binary) << gltf;
  const Loaded l = LoadFile(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  EXPECT_EQ(LoadBytes(gltf, "gltf").status.code(), StatusCode::kInvalidArgument);
  const MeshCheck c = CheckMesh(l.mesh);
  EXPECT_EQ(c.vertices, 6u);
  EXPECT_EQ(c.triangles, 2u);
  EXPECT_NEAR(c.area, 0.5 + 2.0, 1e-12);
  EXPECT_EQ(c.bounds.min(), Vec3d(0, 0, 0));
  EXPECT_EQ(c.bounds.max(), Vec3d(11, 2, 0));
}

TEST(LoadMeshBytesTest, GltfIsReadFromFilesOnly) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  // Fine from the server's files; refused as bytes, by hint and by content (its importers are
  // not registered for bytes: mesh_fuzz crashed them), naming where glTF is read.
  for (const char* relative : {"/glTF2/BoxTextured-glTF/BoxTextured.gltf",
                               "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"}) {
    const std::string path = testing::AssimpModels() + relative;
    ASSERT_TRUE(LoadFile(path).status.ok()) << path;
    const std::string format = std::filesystem::path(path).extension().string().substr(1);
    Loaded l = LoadBytes(ReadBytes(path), format);
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(l.status.message(), "mesh bytes (format \"" + format +
                                      "\"): format not read (formats read: obj, ply, stl, off, nff, "
                                      "fbx); glb and gltf are read only from files in the server's "
                                      "mesh folders");
    l = LoadBytes(ReadBytes(path), "");
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument) << path;
  }
}

TEST(LoadMeshBytesTest, BadInputs) {
  Loaded l = LoadBytes("", "obj");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  l = LoadBytes("v 0 0 0\n", "../obj");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("format hint"));
  l = LoadBytes("this is not a mesh in any format", "xyz");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("mesh bytes (format \"xyz\"): format not read"));
  l = LoadBytes("this is not a mesh in any format", "");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("cannot import mesh bytes (format \"\")"));
  l = LoadBytes("solid x\nendsolid x\n", "stl");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/ply_*): assimp's PLY reader ran past the end of
// these bytes (SEGV) or looped for ever (the comment); a PLY header must now be text lines up to
// an end_header line.
TEST(LoadMeshBytesTest, PlyHeadersAssimpCannotEndAreRefusedBeforeImport) {
  constexpr char kNoEnd[] = "ply\nformat binary_\0";
  constexpr char kControl[] =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\016end_header\n\0\0\0";
  constexpr char kInside[] = "ply\nformat ascii 1.0\nxend_header\n";
  constexpr char kComment[] = "ply\nformat ascii 1.0\ncomment end_header\n";
  const std::string name = "mesh bytes (format \"ply\"): PLY header ";
  const std::pair<std::string, std::string> cases[] = {
      {std::string(kNoEnd, sizeof kNoEnd), name + "without an end_header line in its first 20 bytes"},
      {std::string(kControl, sizeof kControl), name + "line 4 holds a control character"},
      {std::string(kInside, sizeof kInside), name + "without an end_header line in its first 34 bytes"},
      {kComment, name + "without an end_header line in its first 40 bytes"}};
  for (const auto& [bytes, message] : cases) {
    const Loaded l = LoadBytes(bytes, "ply");
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(l.status.message(), message);
  }
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/off_counts_after_magic, ply_upper_case_magic):
// these headers got past the declared-count check and assimp allocated 4.8 GB for each.
TEST(LoadMeshBytesTest, HugeCountsInHeadersAssimpAcceptsAreRefusedBeforeImport) {
  for (const auto& [bytes, format] :
       {std::pair<std::string, std::string>{"OFF400000000 1 0\n1 2 3\n", "off"},
        {"PLY\nformat ascii 1.0\nelement vertex 400000000\nproperty float x\nend_header\n1\n", "ply"}}) {
    const Loaded l = LoadBytes(bytes, format);
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument) << bytes;
    EXPECT_THAT(l.status.message(), HasSubstr("declares 400000000 vertices"));
  }
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/off_face_count_wraps): two face lines without
// indices for one face declared made assimp read far past its faces (SEGV), from bytes and from
// a file whose face lines lie beyond the first 64 KiB.
TEST(LoadMeshBytesTest, OffFaceLinesAssimpCountsBelowZeroAreRefused) {
  const std::string faces = "x\nx\n3 0 1 2\n";
  Loaded l = LoadBytes("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n" + faces, "off");
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr("more OFF face lines without 1 to 9 indices"));
  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / ("off_face_lines_" + std::to_string(getpid()) + ".off");
  std::string big = "OFF\n20000 1 0\n";
  for (int v = 0; v < 20000; ++v) big += "0 0 0\n";
  std::ofstream(path, std::ios::binary) << big << faces;
  l = LoadFile(path.string());
  std::filesystem::remove(path);
  EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(l.status.message(), HasSubstr(path.string() + ": more OFF face lines"));
}

// Found by tests/fuzz/mesh_fuzz (corpus/mesh/refused_*): assimp 5.2.5 crashed on a few KiB
// of MD5 and ASE (reads out of bounds), aborted on an OpenGEX assertion and took gigabytes for
// DirectX, Collada and 3DS files. Only kMeshFormats are read, by hint, extension or content.
TEST(LoadMeshBytesTest, OnlyTheFormatsReadReachAssimp) {
  SKIP_WITHOUT_ASSIMP_MODELS();
  const std::string models = testing::AssimpModels();
  for (const auto& [path, format] : {std::pair<std::string, std::string>{"/MD5/SimpleCube.md5mesh", "md5mesh"},
                                     {"/X/test.x", "x"},
                                     {"/Collada/duck.dae", "dae"},
                                     {"/OpenGEX/Example.ogex", "ogex"},
                                     {"/3DS/RotatingCube.3DS", "3ds"}}) {
    const std::string bytes = ReadBytes(models + path);
    ASSERT_FALSE(bytes.empty()) << path;
    Loaded l = LoadBytes(bytes, format);
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument) << path;
    EXPECT_EQ(l.status.message(), "mesh bytes (format \"" + format +
                                      "\"): format not read (formats read: obj, ply, stl, off, nff, "
                                      "fbx)");
    l = LoadBytes(bytes, "");  // assimp's guess from the content finds no importer for them
    EXPECT_EQ(l.status.code(), StatusCode::kInvalidArgument) << path;
    EXPECT_THAT(l.status.message(), HasSubstr("cannot import mesh bytes (format \"\")")) << path;
    l = LoadFile(models + path);
    EXPECT_THAT(l.status.message(), HasSubstr(models + path + ": format not read")) << path;
  }
  EXPECT_TRUE(LoadBytes(ReadBytes(models + "/PLY/cube.ply"), "").status.ok());  // guessed
}

TEST(LoadMeshBytesTest, ObjKeepsUnusedVerticesInOrder) {
  const Loaded l = LoadBytes("v 5 5 5\nv 0 0 0\nv 1 0 0\nv 7 7 7\nv 0 1 0\nf 2 3 5\n", "obj");
  ASSERT_TRUE(l.status.ok()) << l.status.ToString();
  ASSERT_EQ(l.mesh.vertices.size(), 5u);
  EXPECT_EQ(l.mesh.vertices[0], Vec3d(5, 5, 5));
  EXPECT_EQ(l.mesh.vertices[3], Vec3d(7, 7, 7));
  ASSERT_EQ(l.mesh.triangles.size(), 1u);
  EXPECT_EQ(l.mesh.triangles[0], Eigen::Vector3i(1, 2, 4));
  // A quad is triangulated.
  const Loaded quad = LoadBytes("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", "obj");
  ASSERT_TRUE(quad.status.ok()) << quad.status.ToString();
  EXPECT_EQ(quad.mesh.triangles.size(), 2u);
  EXPECT_DOUBLE_EQ(CheckMesh(quad.mesh).area, 1.0);
}

}  // namespace
}  // namespace mpm
