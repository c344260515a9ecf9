// Scene -> Model + State: sampling counts and volumes, the seed scene, materials, meshes by
// path and by bytes, errors; and the whole 300-frame seed animation in float32.
#include "scene/scene_builder.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/diagnostics.h"
#include "core/solver.h"
#include "geometry/mesh_loader.h"
#include "geometry/tri_mesh.h"
#include "scene/scene_json.h"
#include "support/counting_interrupt.h"
#include "support/test_meshes.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;

std::string MeshDir() {
  const char* env = std::getenv("MPM_MESH_DIR");
  return env && *env ? env : "../shared/meshes";
}

bool HaveSeedMeshes() {
  for (const char* f : {"bunny.obj", "spot.obj", "armadillo.obj"})
    if (!std::filesystem::exists(MeshDir() + "/" + f)) return false;
  return true;
}

#define REQUIRE_SEED_MESHES()                                                              \
  if (!HaveSeedMeshes())                                                                   \
  GTEST_SKIP() << "seed meshes not found in " << MeshDir()                                 \
               << " (set MPM_MESH_DIR to the folder with bunny.obj, spot.obj, armadillo.obj)"

SceneBuildOptions Options() {
  SceneBuildOptions o;
  o.scene_dir = MPM_SCENES_DIR;
  o.mesh_path = {MeshDir()};
  return o;
}

Status Build(const std::string& json, SceneSetup* setup) {
  v1::Scene scene;
  if (Status s = ParseSceneJson(json, "test", &scene); !s.ok()) return s;
  std::vector<std::string> warnings;
  return BuildScene(scene, Options(), setup, &warnings);
}

Status BuildFile(const std::string& file, SceneSetup* setup) {
  v1::Scene scene;
  if (Status s = LoadSceneFile(std::string(MPM_SCENES_DIR) + "/" + file, &scene); !s.ok()) return s;
  std::vector<std::string> warnings;
  return BuildScene(scene, Options(), setup, &warnings);
}

double TotalVolume(const Particles& ps) {
  double v = 0;
  for (Real x : ps.vol0) v += x;
  return v;
}

std::string OneObject(const std::string& shape, const std::string& extra = "") {
  return R"({"domain": {"resolution": 64}, "objects": [{"name": "o", "material": "fluid", )" + shape +
         R"(, "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}})" + extra + "}]}";
}

TEST(SceneBuilderTest, BoxFillIsExactOnTheLattice) {
  SceneSetup s;
  ASSERT_TRUE(Build(OneObject(R"("box": {"size": {"x": 0.25, "y": 0.125, "z": 0.125}})"), &s).ok());
  EXPECT_EQ(s.state.particles.size(), 32u * 16u * 16u);  // spacing dx / 2 = 1/128
  EXPECT_NEAR(TotalVolume(s.state.particles), 0.25 * 0.125 * 0.125, 1e-9);
  EXPECT_FLOAT_EQ(s.state.particles.mass[0], s.state.particles.vol0[0]);  // rho = 1
}

TEST(SceneBuilderTest, SphereAndCylinderVolumesWithinTwoPercent) {
  SceneSetup s;
  ASSERT_TRUE(Build(OneObject(R"("sphere": {"radius": 0.15})"), &s).ok());
  const double sphere = 4.0 / 3 * M_PI * std::pow(0.15, 3);
  EXPECT_NEAR(TotalVolume(s.state.particles), sphere, 0.02 * sphere);
  ASSERT_TRUE(Build(OneObject(R"("cylinder": {"radius": 0.1, "height": 0.2})",
                              R"(, "sampling": {"particles_per_cell": 27})"), &s).ok());
  const double cylinder = M_PI * 0.01 * 0.2;
  EXPECT_NEAR(TotalVolume(s.state.particles), cylinder, 0.02 * cylinder);
  EXPECT_NEAR(s.state.particles.vol0[0], std::pow(1.0 / 64 / 3, 3), 1e-12);
}

TEST(SceneBuilderTest, SameSeedSameParticlesOtherSeedOtherJitter) {
  const std::string shape = R"("sphere": {"radius": 0.1})";
  const std::string jitter = R"(, "sampling": {"jitter": 0.5})";
  SceneSetup a, b, c;
  ASSERT_TRUE(Build(OneObject(shape, jitter), &a).ok());
  ASSERT_TRUE(Build(OneObject(shape, jitter), &b).ok());
  std::string other = OneObject(shape, jitter);
  other.insert(other.size() - 1, R"(, "seed": 99)");
  ASSERT_TRUE(Build(other, &c).ok());
  ASSERT_EQ(a.state.particles.size(), b.state.particles.size());
  EXPECT_EQ(a.state.particles.x, b.state.particles.x);
  EXPECT_NE(a.state.particles.x, c.state.particles.x);
}

TEST(SceneBuilderTest, TransformRotatesScalesAndPlaces) {
  std::string rotated = R"({"domain": {"resolution": 64}, "objects": [{"name": "o", "material": "fluid",
      "box": {"size": {"x": 0.25, "y": 0.125, "z": 0.125}},
      "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}, "rotation_deg": {"x": 0, "y": 0, "z": 90}, "scale": 2}}]})";
  SceneSetup r;
  ASSERT_TRUE(Build(rotated, &r).ok());
  const auto stats = ComputeObjectStats(r.state, 1);
  const Vec3d size = stats[0].hi - stats[0].lo;
  // Scaled by 2 then turned 90 degrees about z: 0.25 x 0.5 x 0.25, centred at 0.5.
  EXPECT_NEAR(size.x(), 0.25, 2.0 / 128);
  EXPECT_NEAR(size.y(), 0.5, 2.0 / 128);
  EXPECT_NEAR(size.z(), 0.25, 2.0 / 128);
  EXPECT_NEAR(stats[0].centroid.x(), 0.5, 1e-3);
  EXPECT_NEAR(TotalVolume(r.state.particles), 8 * 0.25 * 0.125 * 0.125, 0.02 * 8 * 0.0039);
}

// An OBJ of the box [lo, hi] (m in its own units), 12 outward triangles.
std::string BoxObj(const Vec3d& lo, const Vec3d& hi) {
  const TriMesh box = testing::Box(lo, hi);
  std::ostringstream obj;
  obj.precision(17);
  for (const Vec3d& v : box.vertices) obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const Eigen::Vector3i& t : box.triangles)
    obj << "f " << t(0) + 1 << " " << t(1) + 1 << " " << t(2) + 1 << "\n";
  return obj.str();
}

// A mesh of 2 km x 1 km x 0.5 km, far from the origin, fitted into 0.2 m at (0.5, 0.4, 0.3):
// every sampling mode lands inside the domain with the bounding box 0.2 x 0.1 x 0.05 m
// (keep_aspect) or 0.2 x 0.2 x 0.2 m (keep_aspect false), to the sampling's resolution:
// vertices exactly (float32), lattice points within half a spacing inside it, surface points
// on it.
TEST(SceneBuilderTest, FitPlacesAKilometreMeshInEverySamplingMode) {
  const std::string obj = BoxObj(Vec3d(1e4, 0, -3e3), Vec3d(1.2e4, 1e3, -2.5e3));
  const double spacing = 1.0 / 256;  // dx / 2 at resolution 128
  for (const bool keep_aspect : {true, false}) {
    const Vec3d size = keep_aspect ? Vec3d(0.2, 0.1, 0.05) : Vec3d(0.2, 0.2, 0.2);
    const Vec3d lo = Vec3d(0.5, 0.4, 0.3) - size / 2, hi = Vec3d(0.5, 0.4, 0.3) + size / 2;
    for (const v1::Sampling::Mode mode : {v1::Sampling::VOLUME, v1::Sampling::SURFACE,
                                          v1::Sampling::VERTICES}) {
      SCOPED_TRACE(std::string(v1::Sampling::Mode_Name(mode)) + (keep_aspect ? " keep" : " stretch"));
      v1::Scene scene;
      v1::Object* o = scene.add_objects();
      o->set_name("km");
      o->set_material("fluid");
      o->mutable_mesh()->set_data(obj);
      o->mutable_mesh()->set_format("obj");
      v1::Vec3* at = o->mutable_transform()->mutable_translation();
      at->set_x(0.5);
      at->set_y(0.4);
      at->set_z(0.3);
      v1::Fit* fit = o->mutable_transform()->mutable_fit();
      if (keep_aspect) {
        fit->set_size(0.2);
      } else {
        fit->mutable_size_xyz()->set_x(0.2);
        fit->mutable_size_xyz()->set_y(0.2);
        fit->mutable_size_xyz()->set_z(0.2);
        fit->set_keep_aspect(false);
      }
      o->mutable_sampling()->set_mode(mode);
      SceneSetup setup;
      std::vector<std::string> warnings;
      const Status s = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
      ASSERT_TRUE(s.ok()) << s.ToString();
      const auto stats = ComputeObjectStats(setup.state, 1);
      const Vec3d got_lo = stats[0].lo, got_hi = stats[0].hi;
      const double slack = mode == v1::Sampling::VERTICES ? 1e-6 : spacing;
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(got_lo(a), lo(a) - 1e-6) << a;
        EXPECT_LE(got_hi(a), hi(a) + 1e-6) << a;
        EXPECT_NEAR(got_lo(a), lo(a), slack) << a;
        EXPECT_NEAR(got_hi(a), hi(a), slack) << a;
      }
      if (mode == v1::Sampling::VOLUME) {
        const double expected = size.prod() / std::pow(spacing, 3);
        EXPECT_NEAR(double(setup.state.particles.size()), expected, 0.1 * expected);
      }
      EXPECT_TRUE(warnings.empty()) << warnings.front();
    }
  }
}

// spider.obj (Debian's assimp-testmodels; open boundaries, its own units) fitted into 0.5 m:
// it volume-fills with the open-mesh warning under the object's field path.
TEST(SceneBuilderTest, OpenSpiderFitsAndFillsWithAWarning) {
  const std::string path = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " not found (Debian package assimp-testmodels)";
  SceneSetup setup;
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(R"({"domain": {"resolution": 64}, "objects": [
      {"name": "box", "material": "fluid", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
       "transform": {"translation": {"x": 0.2, "y": 0.2, "z": 0.2}}},
      {"name": "spider", "material": "elastic", "mesh": {"path": ")" + path + R"("},
       "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}, "fit": {"size": 0.5}}}]})",
                             "test", &scene)
                  .ok());
  std::vector<std::string> warnings;
  const Status s = BuildScene(scene, Options(), &setup, &warnings);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_FALSE(warnings.empty());
  EXPECT_THAT(warnings.back(), ::testing::MatchesRegex(
                                   "objects\\[1\\]\\.mesh: open mesh \\([0-9]+ boundary edges\\): "
                                   "filled where its winding number exceeds 1/2"));
  const auto stats = ComputeObjectStats(setup.state, 2);
  EXPECT_GT(stats[1].particles, 1000u);
  EXPECT_LE((stats[1].hi - stats[1].lo).maxCoeff(), 0.5);
}

TEST(SceneBuilderTest, SeedSceneLoadsOneParticlePerVertexAsTheSeed) {
  REQUIRE_SEED_MESHES();
  SceneSetup s;
  const Status st = BuildFile("seed.json", &s);
  ASSERT_TRUE(st.ok()) << st.ToString();
  const auto stats = ComputeObjectStats(s.state, 3);
  EXPECT_EQ(stats[0].particles, 35947u);
  EXPECT_EQ(stats[1].particles, 2930u);
  EXPECT_EQ(stats[2].particles, 2502u);
  EXPECT_EQ(s.object_names, (std::vector<std::string>{"bunny", "spot", "armadillo"}));
  EXPECT_EQ(s.model.resolution, Vec3i(128, 128, 128));
  EXPECT_EQ(s.model.time_step.dt, 1e-4);
  EXPECT_EQ(s.frames, 300);
  EXPECT_TRUE(s.output.meshing);
  EXPECT_EQ(s.output.mesh_resolution, 176);
  // p_vol = (dx / 2)^3, rho = 1, x = vertex * scale + offset.
  EXPECT_FLOAT_EQ(s.state.particles.vol0[0], std::pow(1.0f / 256, 3.0f));
  EXPECT_FLOAT_EQ(s.state.particles.mass[0], s.state.particles.vol0[0]);
  EXPECT_EQ(s.model.materials[0].type, MaterialType::kFluid);
  EXPECT_EQ(s.model.materials[2].type, MaterialType::kSnow);
  // Every bunny vertex lies within the seed's placement of the mesh's bounds.
  EXPECT_NEAR(stats[0].lo.x(), 0.5 - 1.5 * 0.094690, 1e-5);
  EXPECT_NEAR(stats[0].hi.y(), 0.2 + 1.5 * 0.187321, 1e-5);
}

TEST(SceneBuilderTest, SeedVolumeFillsEachMeshToItsVolume) {
  REQUIRE_SEED_MESHES();
  SceneSetup s;
  const Status st = BuildFile("seed-volume.json", &s);
  ASSERT_TRUE(st.ok()) << st.ToString();
  EXPECT_NEAR(s.state.particles.vol0[0], std::pow(1.0 / 256, 3), 1e-12);  // 8 per cell
  // Each object's particle volume is its mesh's enclosed volume times scale^3, within 3%.
  const std::pair<const char*, double> meshes[] = {{"bunny.obj", 1.5}, {"spot.obj", 0.1},
                                                   {"armadillo.obj", 0.2}};
  std::vector<double> filled(3, 0);
  for (std::size_t p = 0; p < s.state.particles.size(); ++p)
    filled[s.state.particles.object[p]] += s.state.particles.vol0[p];
  for (int o = 0; o < 3; ++o) {
    TriMesh mesh;
    std::vector<std::string> warnings;
    ASSERT_TRUE(LoadMeshFile(MeshDir() + "/" + meshes[o].first, {}, &mesh, &warnings).ok());
    const double expected = std::abs(CheckMesh(mesh).signed_volume) * std::pow(meshes[o].second, 3);
    EXPECT_NEAR(filled[o], expected, 0.03 * expected) << meshes[o].first;
  }
}

TEST(SceneBuilderTest, EmbeddedMeshBytesGiveTheSameParticlesAsThePath) {
  REQUIRE_SEED_MESHES();
  std::ifstream in(MeshDir() + "/spot.obj", std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  v1::Scene by_path, by_bytes;
  ASSERT_TRUE(LoadSceneFile(std::string(MPM_SCENES_DIR) + "/seed.json", &by_path).ok());
  by_path.mutable_objects()->DeleteSubrange(2, 1);
  by_path.mutable_objects()->DeleteSubrange(0, 1);
  by_bytes = by_path;
  by_bytes.mutable_objects(0)->mutable_mesh()->clear_path();
  by_bytes.mutable_objects(0)->mutable_mesh()->set_data(bytes.str());
  by_bytes.mutable_objects(0)->mutable_mesh()->set_format("obj");
  SceneSetup a, b;
  std::vector<std::string> w;
  SceneBuildOptions no_search;  // bytes need no search path
  ASSERT_TRUE(BuildScene(by_path, Options(), &a, &w).ok());
  ASSERT_TRUE(BuildScene(by_bytes, no_search, &b, &w).ok());
  EXPECT_EQ(a.state.particles.x, b.state.particles.x);
  EXPECT_EQ(a.state.particles.size(), 2930u);
}

TEST(SceneBuilderTest, MaterialOverridesArePerObject) {
  SceneSetup s;
  const Status st = BuildFile("jelly-cubes.json", &s);
  ASSERT_TRUE(st.ok()) << st.ToString();
  ASSERT_EQ(s.model.materials.size(), 3u);
  EXPECT_EQ(s.model.materials[0].youngs_modulus, 2000);
  EXPECT_EQ(s.model.materials[1].youngs_modulus, 5000);
  EXPECT_EQ(s.model.materials[2].youngs_modulus, 20000);
  EXPECT_EQ(s.model.walls[kYMin].friction, Real(0.5));
  EXPECT_EQ(s.model.time_step.mode, TimeStepMode::kCfl);
}

TEST(SceneBuilderTest, NewMaterialParametersReachTheMaterialTable) {
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(R"({"domain": {"resolution": 32},
    "materials": [{"name": "wet_sand", "sand": {"youngs_modulus": 1e5, "poisson_ratio": 0.3,
                                                  "friction_angle_deg": 35, "cohesion": 20}},
                  {"name": "clay", "plasticine": {"yield_stress": 40, "hardening": 7}},
                  {"name": "honey", "fluid": {"viscosity": 0.5}}],
    "objects": [{"name": "a", "material": "wet_sand", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.3, "y": 0.5, "z": 0.5}},
                 "material_overrides": {"sand": {"friction_angle_deg": 25}}},
                {"name": "b", "material": "clay", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.7, "y": 0.5, "z": 0.5}}},
                {"name": "c", "material": "neo_hookean", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.5, "y": 0.2, "z": 0.5}}},
                {"name": "d", "material": "honey", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.5, "y": 0.8, "z": 0.5}}}]})", "test", &scene)
                  .ok());
  SceneSetup s;
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(scene, Options(), &s, &warnings).ok());
  const auto& m = s.model.materials;
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].type, MaterialType::kSand);
  EXPECT_EQ(m[0].friction_angle_deg, 25);  // the override
  EXPECT_EQ(m[0].cohesion, 20);
  EXPECT_FLOAT_EQ(m[0].poisson_ratio, 0.3f);
  EXPECT_EQ(m[1].type, MaterialType::kPlasticine);
  EXPECT_EQ(m[1].yield_stress, 40);
  EXPECT_EQ(m[1].plastic_hardening, 7);
  EXPECT_EQ(m[2].type, MaterialType::kNeoHookean);
  EXPECT_EQ(m[2].youngs_modulus, 5000);  // the built-in default
  EXPECT_EQ(m[3].type, MaterialType::kFluid);
  EXPECT_EQ(m[3].viscosity, 0.5f);
  // The default fixed dt (1e-4 s) keeps honey's bound rho dx^2 / (6 mu) = 3.26e-4 s (rho = 1,
  // dx = 1/32): no warning.
  EXPECT_TRUE(warnings.empty()) << warnings.front();
}

TEST(SceneBuilderTest, AFixedStepAboveTheViscousBoundWarnsNamingTheObject) {
  // rho = 1, dx = 1/32, mu = 10 Pa s: dt <= dx^2 / 60 = 1.6276e-5 s, below the fixed 1e-4 s.
  SceneSetup s;
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(R"({"domain": {"resolution": 32},
    "materials": [{"name": "tar", "fluid": {"viscosity": 10}}],
    "objects": [{"name": "o", "material": "tar", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})", "test", &scene)
                  .ok());
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(scene, Options(), &s, &warnings).ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("objects[0]: material \"tar\" with viscosity 10 Pa s needs "
                                     "substeps of at most rho dx^2 / (6 mu) = 1.6276e-05 s"));
  EXPECT_THAT(warnings[0], HasSubstr("time.fixed.dt is 0.0001 s"));
  // In CFL mode the bound is kept, no warning.
  scene.mutable_time()->mutable_cfl();
  warnings.clear();
  ASSERT_TRUE(BuildScene(scene, Options(), &s, &warnings).ok());
  EXPECT_TRUE(warnings.empty());
}

TEST(SceneBuilderTest, ExampleScenesBuild) {
  for (const char* file : {"default.json", "snowball-wall.json", "jelly-cubes.json",
                           "sandcastle.json", "clay.json", "honey.json"}) {
    SceneSetup s;
    const Status st = BuildFile(file, &s);
    EXPECT_TRUE(st.ok()) << file << ": " << st.ToString();
    EXPECT_GT(s.state.particles.size(), 1000u) << file;
  }
  SceneSetup dam;
  ASSERT_TRUE(BuildFile("dam-break.json", &dam).ok());
  EXPECT_EQ(dam.state.particles.size(), 1048576u);
}

// The collider examples build whole: colliders as written, no particle left out.
TEST(SceneBuilderTest, ColliderExampleScenesBuild) {
  REQUIRE_SEED_MESHES();
  for (const auto& [file, colliders] : std::vector<std::pair<const char*, std::size_t>>{
           {"dam-obstacle.json", 1}, {"paddle.json", 1}, {"ramp.json", 2}}) {
    v1::Scene scene;
    ASSERT_TRUE(LoadSceneFile(std::string(MPM_SCENES_DIR) + "/" + file, &scene).ok()) << file;
    SceneSetup s;
    std::vector<std::string> warnings;
    const Status st = BuildScene(scene, Options(), &s, &warnings);
    ASSERT_TRUE(st.ok()) << file << ": " << st.ToString();
    EXPECT_TRUE(warnings.empty()) << file << ": " << warnings.front();
    EXPECT_EQ(s.model.colliders.size(), colliders) << file;
    EXPECT_EQ(s.collider_names.size(), colliders) << file;
  }
}

TEST(SceneBuilderTest, MissingMeshListsWhereItLooked) {
  SceneSetup s;
  const Status st = Build(OneObject(R"("mesh": {"path": "no-such-mesh.obj"})"), &s);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_THAT(st.message(), HasSubstr("objects[0].mesh.path"));
  EXPECT_THAT(st.message(), HasSubstr("no-such-mesh.obj"));
  EXPECT_THAT(st.message(), HasSubstr("MPM_MESH_PATH"));
}

TEST(SceneBuilderTest, ObjectOutsideTheDomainIsRefused) {
  SceneSetup s;
  std::string json = OneObject(R"("sphere": {"radius": 0.1})");
  json.replace(json.find("\"x\": 0.5"), 8, "\"x\": 0.95");
  const Status st = Build(json, &s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("objects[0]:"));
  EXPECT_THAT(st.message(), HasSubstr("lie outside the domain"));
}

TEST(SceneBuilderTest, MessagesPrintNumbersShort) {
  SceneSetup s;
  // A 1 mm slab between two lattice layers (spacing 1/128 m): no particles.
  Status st = Build(OneObject(R"("box": {"size": {"x": 0.25, "y": 0.25, "z": 0.001}})"), &s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "objects[0]: no particles: the shape is thinner than the spacing 0.0078125 m");
  // A spacing of 2,000,000 m: an integer, printed as one (not 2e+06).
  st = Build(OneObject(R"("box": {"size": {"x": 0.25, "y": 0.25, "z": 0.25}})",
                       R"(, "sampling": {"spacing": 2000000})"),
             &s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("objects[0].sampling: spacing 2000000 m is outside [dx / 8, 4 dx] = "
                                      "[0.00195312, 0.0625]"));
}

TEST(SceneBuilderTest, ParticleLimitIsResourceExhausted) {
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(OneObject(R"("sphere": {"radius": 0.2})"), "t", &scene).ok());
  SceneBuildOptions o = Options();
  o.limits.max_particles = 1000;
  SceneSetup s;
  std::vector<std::string> w;
  const Status st = BuildScene(scene, o, &s, &w);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(st.message(), HasSubstr("above the limit 1000"));
}

TEST(SceneBuilderTest, HugeLatticeIsRefusedBeforeAllocating) {
  SceneSetup s;
  const std::string json = R"({"domain": {"extent": {"x": 100, "y": 100, "z": 100}, "resolution": 1024},
      "objects": [{"name": "o", "material": "fluid", "box": {"size": {"x": 99, "y": 99, "z": 99}},
                   "transform": {"translation": {"x": 50, "y": 50, "z": 50}}}]})";
  const Status st = Build(json, &s);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(st.message(), HasSubstr("objects[0]: the lattice"));
}

TEST(SceneBuilderTest, InterruptStopsSamplingWithCancelled) {
  v1::Scene scene;
  ASSERT_TRUE(ParseSceneJson(OneObject(R"("sphere": {"radius": 0.2})"), "t", &scene).ok());
  SceneSetup plain, checked, stopped;
  std::vector<std::string> w;
  ASSERT_TRUE(BuildScene(scene, Options(), &plain, &w).ok());
  // Never true: the same particles. The sampler is asked once per slab (several here).
  test::CountingInterrupt never;
  SceneBuildOptions o = Options();
  o.cancelled = never.Fn();
  ASSERT_TRUE(BuildScene(scene, o, &checked, &w).ok());
  EXPECT_EQ(checked.state.particles.x, plain.state.particles.x);
  EXPECT_GT(never.calls, 1);
  for (int k : {1, never.calls}) {
    test::CountingInterrupt at(k);
    o.cancelled = at.Fn();
    EXPECT_EQ(BuildScene(scene, o, &stopped, &w).code(), StatusCode::kCancelled) << k;
    EXPECT_EQ(at.calls, k);
    EXPECT_EQ(stopped.state.particles.size(), 0u);
  }
}

// A float32 port of the seed multiplies the fluid's F up to ~7e8 and feeds 0/0 into its Jp from
// frame ~45. Here every quantity stays finite for all 300 frames, the fluid keeps F = I, and
// the three objects end up resting on the floor.
TEST(SeedAnimationTest, AllThreeHundredFramesStayFiniteInFloat32) {
  REQUIRE_SEED_MESHES();
  SceneSetup seed;
  ASSERT_TRUE(BuildFile("seed.json", &seed).ok());
  const auto start = ComputeObjectStats(seed.state, 3);
  Workspace ws;
  for (int f = 0; f < seed.frames; ++f) {
    const Status s = AdvanceFrame(seed.model, &seed.state, &ws);
    ASSERT_TRUE(s.ok()) << "frame " << f + 1 << ": " << s.ToString();
    for (const ObjectStats& o : ComputeObjectStats(seed.state, 3))
      ASSERT_TRUE(o.finite) << "frame " << f + 1;
  }
  EXPECT_EQ(seed.state.substep, 300 * 84);
  const Particles& ps = seed.state.particles;
  double max_f_dev = 0, min_j = 1e9, max_j = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    if (seed.model.materials[ps.material[p]].type != MaterialType::kFluid) continue;
    max_f_dev = std::max(max_f_dev, double((ps.f[p] - Mat3::Identity()).norm()));
    min_j = std::min(min_j, double(ps.j[p]));
    max_j = std::max(max_j, double(ps.j[p]));
  }
  EXPECT_EQ(max_f_dev, 0);
  EXPECT_GT(min_j, 0.2);
  EXPECT_LT(max_j, 5);
  const auto end = ComputeObjectStats(seed.state, 3);
  for (int o = 0; o < 3; ++o) {
    EXPECT_LT(end[o].centroid(1), start[o].centroid(1)) << "object " << o;
    EXPECT_LT(end[o].lo(1), 0.1) << "object " << o << " reached the floor";
  }
}

}  // namespace
}  // namespace mpm
