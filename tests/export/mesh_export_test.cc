// WriteMesh / EncodeMesh: meshes exported to OBJ, PLY and GLB read back with assimp (and with
// our own loader) have the same counts, positions, normals and orientation; our OBJ writer's
// exact bytes, number forms, bitwise round trip and determinism; empty meshes give valid
// files; bad meshes and unwritable targets give errors naming the path, leaving nothing.
#include "export/mesh_export.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <locale>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "geometry/mesh_loader.h"
#include "geometry/tri_mesh.h"
#include "surface/mesher.h"
#include "support/test_meshes.h"
#include "surface/surface_test_util.h"
#include "support/test_files.h"

namespace mpm {
namespace {

using test::ReadBytes;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr MeshFormat kFormats[] = {MeshFormat::kObj, MeshFormat::kPly, MeshFormat::kGlb};

// A SurfaceMesh of a TriMesh, with unit normals from `centre` to each vertex (exact for
// spheres, a fine outward guess for boxes) unless `normals` is false.
SurfaceMesh ToSurface(const TriMesh& mesh, const Vec3d& centre, bool normals = true) {
  SurfaceMesh out;
  for (const Vec3d& v : mesh.vertices) {
    out.vertices.push_back(v.cast<float>());
    if (normals) out.normals.push_back((v - centre).normalized().cast<float>());
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    out.triangles.push_back({static_cast<std::uint32_t>(t(0)), static_cast<std::uint32_t>(t(1)),
                             static_cast<std::uint32_t>(t(2))});
  }
  return out;
}

// A box with awkward coordinates: 8 shared vertices, 12 outward triangles.
SurfaceMesh Cube() {
  const Vec3d lo(0.1, -0.2, 0.3), hi(0.7, 1.234567, 0.9);
  return ToSurface(testing::Box(lo, hi), (lo + hi) / 2);
}

// A triangle as its vertex indices rotated so that the smallest comes first: equal for equal
// orientation, whatever vertex a format starts with.
std::array<std::uint32_t, 3> Canonical(std::array<std::uint32_t, 3> t) {
  while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  return t;
}

bool Near(const aiVector3D& a, const Eigen::Vector3f& b, float tolerance) {
  return std::abs(a.x - b.x()) <= tolerance * std::max(1.f, std::abs(b.x())) &&
         std::abs(a.y - b.y()) <= tolerance * std::max(1.f, std::abs(b.y())) &&
         std::abs(a.z - b.z()) <= tolerance * std::max(1.f, std::abs(b.z()));
}

// Every mesh of the node tree under `node` whose node name is `name`.
bool HasNodeNamed(const aiNode* node, const std::string& name) {
  if (node == nullptr) return false;
  if (name == node->mName.C_Str()) return true;
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    if (HasNodeNamed(node->mChildren[c], name)) return true;
  }
  return false;
}

bool HasMaterialNamed(const aiScene& scene, const std::string& name) {
  for (unsigned m = 0; m < scene.mNumMaterials; ++m) {
    aiString n;
    if (scene.mMaterials[m]->Get(AI_MATKEY_NAME, n) == AI_SUCCESS && name == n.C_Str()) return true;
  }
  return false;
}

// Reads `path` with assimp and checks it holds `mesh` exactly up to vertex order: same counts,
// each vertex at an original position (within float text precision) with its normal, and the
// same triangles with the same orientation.
void ExpectSameMesh(const fs::path& path, const SurfaceMesh& mesh, bool check_normals = true) {
  SCOPED_TRACE(path.string());
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_JoinIdenticalVertices);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  const aiMesh& in = *scene->mMeshes[0];
  ASSERT_EQ(in.mNumVertices, mesh.vertices.size());
  ASSERT_EQ(in.mNumFaces, mesh.triangles.size());
  ASSERT_NE(in.mNormals, nullptr) << "no normals";
  // Map each read vertex to the original at its position (positions are distinct).
  std::vector<std::uint32_t> original(in.mNumVertices);
  std::set<std::uint32_t> used;
  for (unsigned v = 0; v < in.mNumVertices; ++v) {
    bool found = false;
    for (std::uint32_t o = 0; o < mesh.vertices.size() && !found; ++o) {
      if (Near(in.mVertices[v], mesh.vertices[o], 1e-6f)) {
        original[v] = o;
        found = true;
      }
    }
    ASSERT_TRUE(found) << "vertex " << v << " at " << in.mVertices[v].x << " " << in.mVertices[v].y
                       << " " << in.mVertices[v].z << " is not an original vertex";
    used.insert(original[v]);
    if (check_normals) {
      EXPECT_TRUE(Near(in.mNormals[v], mesh.normals[original[v]], 1e-6f)) << "normal of " << v;
    }
  }
  EXPECT_EQ(used.size(), mesh.vertices.size());
  std::multiset<std::array<std::uint32_t, 3>> expected, got;
  for (const auto& t : mesh.triangles) expected.insert(Canonical(t));
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    ASSERT_EQ(in.mFaces[f].mNumIndices, 3u);
    const unsigned* i = in.mFaces[f].mIndices;
    got.insert(Canonical({original[i[0]], original[i[1]], original[i[2]]}));
  }
  EXPECT_EQ(got, expected) << "triangles or their orientation changed";
}

// Our own loader: the mesh is closed and outward (positive volume).
void ExpectClosedOutward(const fs::path& path, const SurfaceMesh& mesh, double volume) {
  SCOPED_TRACE(path.string());
  TriMesh loaded;
  const Status s = LoadMeshFile(path.string(), {}, &loaded, nullptr);
  ASSERT_TRUE(s.ok()) << s.ToString();
  const MeshCheck check = CheckMesh(loaded);
  EXPECT_EQ(check.vertices, mesh.vertices.size());
  EXPECT_EQ(check.triangles, mesh.triangles.size());
  EXPECT_TRUE(check.closed());
  EXPECT_NEAR(check.signed_volume, volume, 1e-5 * volume);
}

// The GLB container: header, 4-byte aligned chunks; returns the JSON chunk parsed.
nlohmann::json GlbJson(const std::string& glb, bool expect_bin) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, glb.data() + at, 4);
    return v;
  };
  EXPECT_GE(glb.size(), 20u);
  if (glb.size() < 20) return {};
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(u32(4), 2u) << "glTF container version";
  EXPECT_EQ(u32(8), glb.size()) << "declared length";
  EXPECT_EQ(glb.size() % 4, 0u);
  const std::uint32_t json_length = u32(12);
  EXPECT_EQ(glb.substr(16, 4), "JSON");
  EXPECT_EQ(json_length % 4, 0u);
  const std::size_t after = 20 + json_length;
  if (expect_bin) {
    EXPECT_GE(glb.size(), after + 8);
    if (glb.size() >= after + 8) {
      EXPECT_EQ(glb.substr(after + 4, 4), std::string("BIN\0", 4));
      EXPECT_EQ(after + 8 + u32(after), glb.size());
    }
  } else {
    EXPECT_EQ(after, glb.size()) << "no BIN chunk expected";
  }
  return nlohmann::json::parse(glb.substr(20, json_length));
}

// An OBJ's v and vn lines through strtof (exact), and its f lines' indices (0-based), checking
// that every corner is "a//a" (position and normal shared).
struct ParsedObj {
  std::vector<Eigen::Vector3f> v, vn;
  std::vector<std::array<std::uint32_t, 3>> f;
};

ParsedObj ParseObj(const std::string& obj) {
  ParsedObj out;
  std::istringstream in(obj);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag == "v" || tag == "vn") {
      std::string x, y, z;
      words >> x >> y >> z;
      (tag == "v" ? out.v : out.vn)
          .emplace_back(std::strtof(x.c_str(), nullptr), std::strtof(y.c_str(), nullptr),
                        std::strtof(z.c_str(), nullptr));
    } else if (tag == "f") {
      std::array<std::uint32_t, 3> face{};
      int corners = 0;
      for (std::string corner; words >> corner; ++corners) {
        const std::size_t slashes = corner.find("//");
        EXPECT_NE(slashes, std::string::npos) << line;
        if (slashes == std::string::npos) continue;
        EXPECT_EQ(corner.substr(0, slashes), corner.substr(slashes + 2)) << line;
        const int index = std::stoi(corner.substr(0, slashes));
        EXPECT_GE(index, 1) << line;
        if (corners < 3) face[corners] = static_cast<std::uint32_t>(index - 1);
      }
      EXPECT_EQ(corners, 3) << line;
      out.f.push_back(face);
    }
  }
  return out;
}

bool SameBits(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::memcmp(a.data(), b.data(), sizeof(float) * 3) == 0;
}

bool SameBits(const aiVector3D& a, const Eigen::Vector3f& b) {
  return SameBits(Eigen::Vector3f(a.x, a.y, a.z), b);
}

// A ball of lattice particles meshed as the service meshes them (unit normals from the density
// gradient, coordinates in (0, 1)): ~3k vertices.
SurfaceMesh MesherBall() {
  MesherOptions options;
  options.resolution = 64;
  Mesher mesher(Vec3(1, 1, 1), options);
  SurfaceMesh mesh;
  EXPECT_TRUE(mesher.Build(testing::LatticeBall(Vec3d(0.5, 0.5, 0.5), 0.3, 1.0 / 64), &mesh).ok());
  return mesh;
}

class MeshExportTest : public ::testing::Test {
 protected:

  fs::path Path(MeshFormat format, const std::string& stem = "frame_0042_bunny") const {
    return dir_ / (stem + "." + std::string(MeshFormatExtension(format)));
  }

  test::TestDir dir_holder_{"mesh_export"};
  const fs::path dir_ = dir_holder_.path();
};

TEST(MeshFormatTest, ParseAndName) {
  MeshFormat f = MeshFormat::kPly;
  ASSERT_TRUE(ParseMeshFormat("obj", &f).ok());
  EXPECT_EQ(f, MeshFormat::kObj);
  ASSERT_TRUE(ParseMeshFormat(".GLB", &f).ok());
  EXPECT_EQ(f, MeshFormat::kGlb);
  ASSERT_TRUE(ParseMeshFormat("Ply", &f).ok());
  EXPECT_EQ(f, MeshFormat::kPly);
  const Status s = ParseMeshFormat("fbx", &f);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "unknown mesh format \"fbx\": expected \"obj\", \"ply\" or \"glb\"");
  EXPECT_EQ(f, MeshFormat::kPly);
  EXPECT_FALSE(ParseMeshFormat("", &f).ok());
  for (MeshFormat format : kFormats) {
    MeshFormat back;
    ASSERT_TRUE(ParseMeshFormat(MeshFormatName(format), &back).ok());
    EXPECT_EQ(back, format);
    EXPECT_EQ(MeshFormatExtension(format), MeshFormatName(format));
  }
  EXPECT_EQ(MeshFormatName(MeshFormat::kGlb), "glb");
}

TEST_F(MeshExportTest, CubeReadsBackWithTheSameMeshInEveryFormat) {
  const SurfaceMesh cube = Cube();
  const double volume = 0.6 * (1.234567 + 0.2) * 0.6;
  for (MeshFormat format : kFormats) {
    const fs::path path = Path(format);
    FileDigest digest;
    const Status s = WriteMesh(cube, format, path, "bunny", "fluid", &digest);
    ASSERT_TRUE(s.ok()) << s.ToString();
    ExpectSameMesh(path, cube);
    ExpectClosedOutward(path, cube, volume);
    // The digest is the file's; EncodeMesh gives the same bytes.
    const std::string bytes = ReadBytes(path);
    EXPECT_EQ(digest.bytes, bytes.size());
    EXPECT_EQ(digest.crc32, Crc32(0, bytes));
    std::string encoded;
    ASSERT_TRUE(EncodeMesh(cube, format, "bunny", "fluid", &encoded).ok());
    EXPECT_EQ(encoded, bytes);
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 3)
      << "one file per format, no .mtl, no temporary file";
}

TEST_F(MeshExportTest, IcosphereReadsBackWithTheSameMeshInEveryFormat) {
  const SurfaceMesh sphere = ToSurface(testing::Icosphere(Vec3d(0.5, 0.25, -3), 0.2, 3), Vec3d(0.5, 0.25, -3));
  ASSERT_EQ(sphere.vertices.size(), 642u);
  ASSERT_EQ(sphere.triangles.size(), 1280u);
  for (MeshFormat format : kFormats) {
    const fs::path path = Path(format, "frame_0001_sphere");
    ASSERT_TRUE(WriteMesh(sphere, format, path, "sphere").ok());
    ExpectSameMesh(path, sphere);
    TriMesh loaded;
    ASSERT_TRUE(LoadMeshFile(path.string(), {}, &loaded, nullptr).ok());
    const MeshCheck check = CheckMesh(loaded);
    EXPECT_TRUE(check.closed());
    EXPECT_GT(check.signed_volume, 0.9 * 4.0 / 3.0 * std::numbers::pi * 0.008);
  }
}

TEST_F(MeshExportTest, ObjTextHasSharedIndicesNormalsExactFloatsAndNoMtllib) {
  const SurfaceMesh cube = Cube();
  std::string obj;
  ASSERT_TRUE(EncodeMesh(cube, MeshFormat::kObj, "bunny", "fluid", &obj).ok());
  EXPECT_THAT(obj, Not(HasSubstr("mtllib")));
  EXPECT_THAT(obj, HasSubstr("\ng bunny\n"));
  EXPECT_THAT(obj, HasSubstr("\nusemtl fluid\n"));
  // "f a//a b//b c//c": position and normal indices are the same (shared, 1-based).
  const ParsedObj parsed = ParseObj(obj);
  ASSERT_EQ(parsed.v.size(), 8u) << "one v per shared vertex";
  ASSERT_EQ(parsed.vn.size(), 8u);
  // Every vertex is used: the mesh's order, the same triangles; strtof of the text gives back
  // every original float exactly.
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_TRUE(SameBits(parsed.v[i], cube.vertices[i])) << i << ": " << parsed.v[i].transpose();
    EXPECT_TRUE(SameBits(parsed.vn[i], cube.normals[i])) << i << ": " << parsed.vn[i].transpose();
  }
  EXPECT_EQ(parsed.f, cube.triangles);
}

// The whole file of a tetrahedron, byte for byte (obj_writer.h): vertex 1 is used by no
// triangle, so it is left out and the others are numbered 1-4 in the mesh's order.
TEST_F(MeshExportTest, ObjBytesOfATetrahedron) {
  SurfaceMesh tetra;
  tetra.vertices = {{0.1f, -0.2f, 0.3f}, {7, 8, 9}, {1.5f, -0.2f, 0.3f}, {0.1f, 1.25f, 0.3f},
                    {0.1f, -0.2f, 2.000001f}};
  tetra.normals = {{-0.57735026f, -0.57735026f, -0.57735026f}, {0, 0, 1}, {1, 1e-5f, -0.0f},
                   {3e-7f, 1, 0}, {0, 0, 1}};
  tetra.triangles = {{0, 3, 2}, {0, 2, 4}, {0, 4, 3}, {2, 3, 4}};
  std::string obj;
  ASSERT_TRUE(EncodeMesh(tetra, MeshFormat::kObj, "tetra", "jelly", &obj).ok());
  EXPECT_EQ(obj,
            "# mpm-service mesh: 4 vertices, 4 triangles\n"
            "v 0.1 -0.2 0.3\n"
            "v 1.5 -0.2 0.3\n"
            "v 0.1 1.25 0.3\n"
            "v 0.1 -0.2 2.000001\n"
            "vn -0.57735026 -0.57735026 -0.57735026\n"
            "vn 1 0.00001 -0\n"
            "vn 3e-07 1 0\n"
            "vn 0 0 1\n"
            "g tetra\n"
            "usemtl jelly\n"
            "f 1//1 3//3 2//2\n"
            "f 1//1 2//2 4//4\n"
            "f 1//1 4//4 3//3\n"
            "f 2//2 3//3 4//4\n");
}

// Fixed notation from 1e-6 to 1e7, outside the shorter of fixed and exponent; the shortest
// digits either way, and strtof gives every float back.
TEST_F(MeshExportTest, ObjNumberForms) {
  SurfaceMesh mesh;
  mesh.vertices = {{1e-6f, 9.99999e-7f, 1234567.2f},
                   {1e7f, -9999999.0f, 123456789.0f},
                   {std::numeric_limits<float>::min(), -std::numeric_limits<float>::max(),
                    std::numeric_limits<float>::denorm_min()},
                   {0.333333343f, -0.00012345678f, 0.0001f}};
  mesh.normals.assign(4, Eigen::Vector3f(0, 0, 1));
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  std::string obj;
  ASSERT_TRUE(EncodeMesh(mesh, MeshFormat::kObj, "numbers", "", &obj).ok());
  EXPECT_THAT(obj, HasSubstr("\nv 0.000001 9.99999e-07 1234567.2\n"
                             "v 1e+07 -9999999 123456792\n"
                             "v 1.1754944e-38 -3.4028235e+38 1e-45\n"
                             "v 0.33333334 -0.00012345678 0.0001\n"));
  const ParsedObj parsed = ParseObj(obj);
  ASSERT_EQ(parsed.v.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_TRUE(SameBits(parsed.v[i], mesh.vertices[i])) << i << ": " << parsed.v[i].transpose();
}

// assimp's importer reads our OBJ back bitwise: every corner of every face has the original
// position and normal, faces in order, corners in order (so the same orientation). Meshes in
// (-1, 1), where assimp's float parsing is exact (obj_writer.h): the mesher's own output and
// an icosphere with unit normals.
TEST_F(MeshExportTest, ObjReadsBackThroughAssimpBitwise) {
  const SurfaceMesh ball = MesherBall();
  const SurfaceMesh sphere =
      ToSurface(testing::Icosphere(Vec3d(0.1, -0.25, 0.3), 0.6, 3), Vec3d(0.1, -0.25, 0.3));
  ASSERT_GT(ball.vertices.size(), 1000u);
  ASSERT_EQ(ball.normals.size(), ball.vertices.size());
  for (const SurfaceMesh* mesh : {&ball, &sphere}) {
    std::string obj;
    ASSERT_TRUE(EncodeMesh(*mesh, MeshFormat::kObj, "ball", "fluid", &obj).ok());
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFileFromMemory(obj.data(), obj.size(), 0, "obj");
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_EQ(scene->mNumMeshes, 1u);
    const aiMesh& in = *scene->mMeshes[0];
    ASSERT_EQ(in.mNumFaces, mesh->triangles.size());
    ASSERT_NE(in.mNormals, nullptr);
    std::size_t positions = 0, normals = 0;
    for (unsigned f = 0; f < in.mNumFaces; ++f) {
      ASSERT_EQ(in.mFaces[f].mNumIndices, 3u);
      for (int c = 0; c < 3; ++c) {
        const unsigned read = in.mFaces[f].mIndices[c];
        const std::uint32_t original = mesh->triangles[f][c];
        positions += !SameBits(in.mVertices[read], mesh->vertices[original]);
        normals += !SameBits(in.mNormals[read], mesh->normals[original]);
      }
    }
    EXPECT_EQ(positions, 0u) << "corners whose position changed, of " << 3 * in.mNumFaces;
    EXPECT_EQ(normals, 0u) << "corners whose normal changed, of " << 3 * in.mNumFaces;
  }
}

// A global C++ locale with a decimal comma (what a stream-based writer would pick up) changes
// nothing; encoding twice gives the same bytes.
struct DecimalComma : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

TEST_F(MeshExportTest, ObjIsDeterministicAndLocaleIndependent) {
  const SurfaceMesh ball = MesherBall();
  std::string first, second, comma;
  ASSERT_TRUE(EncodeMesh(ball, MeshFormat::kObj, "ball", "fluid", &first).ok());
  ASSERT_TRUE(EncodeMesh(ball, MeshFormat::kObj, "ball", "fluid", &second).ok());
  EXPECT_TRUE(first == second) << "two encodes differ";
  const std::locale previous = std::locale::global(std::locale(std::locale::classic(), new DecimalComma));
  const Status s = EncodeMesh(ball, MeshFormat::kObj, "ball", "fluid", &comma);
  std::locale::global(previous);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(first == comma) << "the global locale changed the bytes";
  EXPECT_EQ(first.find(',', first.find('\n')), std::string::npos) << "a comma after the comment";
}

TEST_F(MeshExportTest, PlyAndGlbLayouts) {
  const SurfaceMesh cube = Cube();
  std::string ply;
  ASSERT_TRUE(EncodeMesh(cube, MeshFormat::kPly, "bunny", "fluid", &ply).ok());
  EXPECT_TRUE(ply.starts_with("ply\nformat binary_little_endian 1.0\n"));
  for (const char* line : {"\nelement vertex 8\n", "\nproperty float x\n", "\nproperty float nz\n",
                           "\nelement face 12\n", "\nproperty list uchar int vertex_index\n"}) {
    EXPECT_THAT(ply, HasSubstr(line));
  }
  const std::size_t header = ply.find("end_header\n") + 11;
  EXPECT_EQ(ply.size(), header + 8 * 24 + 12 * (1 + 12)) << "8 x (xyz nxnynz), 12 x (n, 3 ints)";

  std::string glb;
  ASSERT_TRUE(EncodeMesh(cube, MeshFormat::kGlb, "bunny", "fluid", &glb).ok());
  const nlohmann::json gltf = GlbJson(glb, true);
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  ASSERT_EQ(gltf["nodes"].size(), 1u);
  EXPECT_EQ(gltf["nodes"][0]["name"], "bunny");
  EXPECT_EQ(gltf["nodes"][0]["mesh"], 0);
  ASSERT_EQ(gltf["meshes"].size(), 1u);
  const nlohmann::json& primitive = gltf["meshes"][0]["primitives"][0];
  EXPECT_EQ(primitive.value("mode", 4), 4) << "triangles";
  EXPECT_TRUE(primitive["attributes"].contains("POSITION"));
  EXPECT_TRUE(primitive["attributes"].contains("NORMAL"));
  const nlohmann::json& indices = gltf["accessors"][primitive["indices"].get<int>()];
  EXPECT_EQ(indices["count"], 36);
  EXPECT_EQ(indices["componentType"], 5125) << "uint32";
  EXPECT_EQ(gltf["accessors"][primitive["attributes"]["POSITION"].get<int>()]["count"], 8);
  EXPECT_EQ(gltf["materials"][primitive["material"].get<int>()]["name"], "fluid");
  EXPECT_FALSE(gltf.contains("extensionsRequired"));
}

TEST_F(MeshExportTest, NamesKeepObjectAndMaterialAndAreCleaned) {
  const SurfaceMesh cube = Cube();
  for (MeshFormat format : {MeshFormat::kObj, MeshFormat::kGlb}) {
    const fs::path path = Path(format);
    ASSERT_TRUE(WriteMesh(cube, format, path, "snow ball\nv 9 9 9", "").ok());
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), aiProcess_JoinIdenticalVertices);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    EXPECT_TRUE(HasNodeNamed(scene->mRootNode, "snow_ball_v_9_9_9")) << path;
    // No material name given: the object's.
    EXPECT_TRUE(HasMaterialNamed(*scene, "snow_ball_v_9_9_9")) << path;
    EXPECT_EQ(scene->mMeshes[0]->mNumVertices, 8u) << "the newline did not start a statement";
  }
  std::string obj;
  ASSERT_TRUE(EncodeMesh(cube, MeshFormat::kObj, " snow\tball ", "wet\x7f snow\r", &obj).ok());
  EXPECT_THAT(obj, HasSubstr("\ng _snow_ball_\nusemtl wet__snow_\nf "));
}

TEST_F(MeshExportTest, MissingNormalsAreComputedOutward) {
  const Vec3d lo(0, 0, 0), hi(1, 2, 3);
  const SurfaceMesh cube = ToSurface(testing::Box(lo, hi), (lo + hi) / 2, /*normals=*/false);
  ASSERT_TRUE(cube.normals.empty());
  for (MeshFormat format : kFormats) {
    const fs::path path = Path(format);
    ASSERT_TRUE(WriteMesh(cube, format, path, "box").ok());
    ExpectSameMesh(path, cube, /*check_normals=*/false);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), aiProcess_JoinIdenticalVertices);
    ASSERT_NE(scene, nullptr);
    const aiMesh& in = *scene->mMeshes[0];
    for (unsigned v = 0; v < in.mNumVertices; ++v) {
      const aiVector3D n = in.mNormals[v];
      const Eigen::Vector3f out = Eigen::Vector3f(in.mVertices[v].x, in.mVertices[v].y, in.mVertices[v].z) -
                                  ((lo + hi) / 2).cast<float>();
      EXPECT_NEAR(n.Length(), 1.0f, 1e-5f);
      EXPECT_GT(n.x * out.x() + n.y * out.y() + n.z * out.z(), 0) << path << " vertex " << v;
    }
  }
}

TEST_F(MeshExportTest, EmptyMeshGivesValidFilesInEveryFormat) {
  SurfaceMesh empty;
  empty.vertices.push_back({1, 2, 3});  // a stray vertex without triangles is dropped
  for (MeshFormat format : kFormats) {
    const fs::path path = Path(format, "frame_0007_gone");
    FileDigest digest;
    const Status s = WriteMesh(empty, format, path, "gone", "fluid", &digest);
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_EQ(digest.bytes, fs::file_size(path));
  }
  EXPECT_EQ(ReadBytes(Path(MeshFormat::kObj, "frame_0007_gone")),
            "# mpm-service: object without a surface in this frame\ng gone\nusemtl fluid\n");
  EXPECT_EQ(ReadBytes(Path(MeshFormat::kPly, "frame_0007_gone")),
            "ply\nformat binary_little_endian 1.0\n"
            "comment mpm-service: object without a surface in this frame\n"
            "element vertex 0\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\n"
            "element face 0\nproperty list uchar int vertex_index\nend_header\n");
  const nlohmann::json gltf = GlbJson(ReadBytes(Path(MeshFormat::kGlb, "frame_0007_gone")), false);
  EXPECT_EQ(gltf["asset"]["version"], "2.0");
  EXPECT_EQ(gltf["scene"], 0);
  EXPECT_EQ(gltf["scenes"], nlohmann::json::parse(R"([{"nodes": [0]}])"));
  EXPECT_EQ(gltf["nodes"], nlohmann::json::parse(R"([{"name": "gone"}])"));
  EXPECT_EQ(gltf["materials"][0]["name"], "fluid");
  EXPECT_FALSE(gltf.contains("meshes"));
  EXPECT_FALSE(gltf.contains("buffers")) << "glTF forbids empty arrays";
  EXPECT_FALSE(gltf.contains("accessors"));

  // assimp reads the OBJ and the GLB as scenes without meshes (its PLY reader refuses a PLY
  // without vertices; other PLY readers take it).
  for (MeshFormat format : {MeshFormat::kObj, MeshFormat::kGlb}) {
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(Path(format, "frame_0007_gone").string(), 0);
    ASSERT_NE(scene, nullptr) << MeshFormatName(format) << ": " << importer.GetErrorString();
    EXPECT_EQ(scene->mNumMeshes, 0u);
  }
}

TEST_F(MeshExportTest, BadMeshesAreRefusedAndNothingIsWritten) {
  SurfaceMesh mesh = Cube();
  mesh.triangles[5][1] = 8;
  const fs::path path = Path(MeshFormat::kObj);
  Status s = WriteMesh(mesh, MeshFormat::kObj, path, "bunny");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path.string()));
  EXPECT_THAT(s.message(), HasSubstr("triangle 5 uses vertex 8 of 8"));

  mesh = Cube();
  mesh.normals.pop_back();
  s = WriteMesh(mesh, MeshFormat::kGlb, path, "bunny");
  EXPECT_THAT(s.message(), HasSubstr("7 normals for 8 vertices"));

  mesh = Cube();
  mesh.vertices[3].y() = std::numeric_limits<float>::quiet_NaN();
  std::string bytes = "old";
  s = EncodeMesh(mesh, MeshFormat::kPly, "bunny", "", &bytes);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("vertex 3 has a non-finite coordinate"));
  EXPECT_TRUE(bytes.empty());
  mesh.vertices[3].y() = -std::numeric_limits<float>::infinity();
  bytes = "old";
  s = EncodeMesh(mesh, MeshFormat::kObj, "bunny", "", &bytes);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("vertex 3 has a non-finite coordinate"));
  EXPECT_TRUE(bytes.empty());
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(MeshExportTest, UnwritableTargetsNameThePathAndLeaveNoTemporaryFile) {
  const SurfaceMesh cube = Cube();
  for (MeshFormat format : kFormats) {
    const fs::path missing = dir_ / "no_such_folder" / "frame_0000_bunny.obj";
    Status s = WriteMesh(cube, format, missing, "bunny");
    EXPECT_EQ(s.code(), StatusCode::kNotFound);
    EXPECT_THAT(s.message(), HasSubstr("cannot write " + missing.string()));
    EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));

    // The target is a folder: the bytes are written, the rename fails, the temporary goes.
    const fs::path taken = dir_ / "taken";
    fs::create_directories(taken);
    s = WriteMesh(cube, format, taken, "bunny");
    EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
    EXPECT_THAT(s.message(), HasSubstr("cannot write " + taken.string() + ": rename: "));
  }
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename(), "taken") << "left behind: " << entry.path();
}

}  // namespace
}  // namespace mpm
