// Admission (scene/admission.h): the particle estimate is an upper bound within a stated factor
// of the count BuildScene samples, for each shape and sampling mode; hostile scenes are refused
// with the field path before any sampling (SamplerRuns() does not move); the memory limit.
#include "scene/admission.h"

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geometry/mesh_loader.h"
#include "scene/scene_builder.h"
#include "scene/scene_colliders.h"
#include "scene/scene_json.h"
#include "support/hostile_scenes.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;

constexpr char kCubeObj[] =
    "v -0.5 -0.5 -0.5\n"
    "v 0.5 -0.5 -0.5\n"
    "v 0.5 0.5 -0.5\n"
    "v -0.5 0.5 -0.5\n"
    "v -0.5 -0.5 0.5\n"
    "v 0.5 -0.5 0.5\n"
    "v 0.5 0.5 0.5\n"
    "v -0.5 0.5 0.5\n"
    "f 1 3 2\n"
    "f 1 4 3\n"
    "f 5 6 7\n"
    "f 5 7 8\n"
    "f 1 2 6\n"
    "f 1 6 5\n"
    "f 4 7 3\n"
    "f 4 8 7\n"
    "f 1 5 8\n"
    "f 1 8 4\n"
    "f 2 3 7\n"
    "f 2 7 6\n";

// One object at the domain's centre, at resolution 32, from its JSON fields.
v1::Scene OneObject(const std::string& fields) {
  v1::Scene scene;
  const std::string json = R"({"domain": {"resolution": 32}, "objects": [{"name": "o",
      "material": "elastic", "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}
      )" + fields + "}]}";
  EXPECT_TRUE(ParseSceneJson(json, "t", &scene).ok()) << json;
  return scene;
}

// The meshes of `scene`'s objects (embedded bytes only), as BuildScene loads them.
std::vector<TriMesh> Meshes(const v1::Scene& scene) {
  std::vector<TriMesh> meshes(scene.objects_size());
  for (int i = 0; i < scene.objects_size(); ++i) {
    if (scene.objects(i).has_mesh()) {
      EXPECT_TRUE(LoadMeshBytes(scene.objects(i).mesh().data(), scene.objects(i).mesh().format(),
                                MeshLoadLimits{}, &meshes[i], nullptr)
                      .ok());
    }
  }
  return meshes;
}

struct BoundCase {
  const char* name;
  std::string fields;  // after the transform's translation: more transform, then shape
  double factor;       // estimate <= factor * real
};

TEST(AdmissionTest, ParticleEstimateIsAnUpperBoundWithinItsFactor) {
  const std::string mesh = R"(, "mesh": {"format": "obj", "data": ")" +
                           std::string(kCubeObj) + "\"}";
  std::vector<BoundCase> cases = {
      {"box", R"(}, "box": {"size": {"x": 0.3, "y": 0.2, "z": 0.25}})", 1.1},
      {"rotated box", R"(, "rotationDeg": {"x": 30, "y": 45}}, "box": {"size": {"x": 0.3, "y": 0.2, "z": 0.25}})", 2.0},
      {"sphere", R"(}, "sphere": {"radius": 0.2})", 2.0},
      {"jittered ellipsoid", R"(, "scaleXyz": {"x": 1, "y": 0.5, "z": 1.5}, "rotationDeg": {"z": 20}}, "sphere": {"radius": 0.15}, "sampling": {"jitter": 0.5})", 2.5},
      {"cylinder", R"(, "rotationDeg": {"x": 90}}, "cylinder": {"radius": 0.15, "height": 0.3})", 2.0},
      {"mesh volume", R"(, "scale": 0.3})" + mesh, 1.2},
      {"mesh surface", R"(, "scale": 0.3})" + mesh + R"(, "sampling": {"mode": "SURFACE"})", 2.5},
      {"mesh vertices", R"(, "scale": 0.3})" + mesh + R"(, "sampling": {"mode": "VERTICES"})", 1.0},
  };
  for (BoundCase& c : cases) {
    // JSON strings cannot hold raw newlines: escape the OBJ text.
    for (std::size_t p = c.fields.find('\n'); p != std::string::npos; p = c.fields.find('\n', p))
      c.fields.replace(p, 1, "\\n");
    // Embedded data is base64 in JSON: set the raw bytes afterwards instead.
    std::string fields = c.fields;
    const bool has_mesh = fields.find("\"mesh\"") != std::string::npos;
    if (has_mesh) fields.replace(fields.find("\"data\": \""), fields.find("\"}", fields.find("\"data\"")) - fields.find("\"data\": \"") + 1, "\"data\": \"\"");
    v1::Scene scene = OneObject(fields);
    if (has_mesh) scene.mutable_objects(0)->mutable_mesh()->set_data(kCubeObj);
    SceneEstimate estimate;
    ASSERT_TRUE(EstimateScene(scene, Meshes(scene), &estimate).ok()) << c.name;
    SceneSetup setup;
    std::vector<std::string> warnings;
    const Status built = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
    ASSERT_TRUE(built.ok()) << c.name << ": " << built.ToString();
    const double real = double(setup.state.particles.size());
    const double estimated = double(estimate.objects[0].particles);
    EXPECT_GE(estimated, real) << c.name;
    EXPECT_LE(estimated, c.factor * real) << c.name << ": " << estimated << " for " << real;
    EXPECT_EQ(estimate.particles, estimate.objects[0].particles);
    EXPECT_GT(estimate.blocks, 0u);
    EXPECT_GT(estimate.engine_bytes, estimate.frame_bytes);
  }
}

// Builds `json` with default limits; the sampler must not have run.
Status BuildWithoutSampling(const char* json) {
  v1::Scene scene;
  EXPECT_TRUE(ParseSceneJson(json, "hostile", &scene).ok());
  const std::int64_t before = SamplerRuns();
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status st = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
  EXPECT_EQ(SamplerRuns(), before) << st.ToString();
  EXPECT_EQ(setup.state.particles.size(), 0u);
  return st;
}

TEST(AdmissionTest, HugeBoxIsRefusedBeforeSampling) {
  const Status st = BuildWithoutSampling(test::kHugeBoxScene);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  // 0.98 m at dx / 8 = 1 / 512 m: 502^3 lattice cells, all inside the box.
  EXPECT_THAT(st.message(), HasSubstr("objects[0].sampling: about 126506008 particles (estimate) "
                                      "above the limit 20000000"));
}

TEST(AdmissionTest, EmbeddedCubeAtResolution1024IsRefusedBeforeFilling) {
  const Status st = BuildWithoutSampling(test::kEmbeddedCubeScene);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(st.message(), HasSubstr("objects[0]: the lattice at spacing 0.000488281 m has 6270219584 cells, above the limit 134217728"));
  EXPECT_THAT(st.message(), HasSubstr("objects[0].sampling: about "));
  EXPECT_THAT(st.message(), HasSubstr("particles (estimate) above the limit 20000000"));
}

TEST(AdmissionTest, MeshOutsideTheDomainIsRefusedBeforeFilling) {
  const Status st = BuildWithoutSampling(test::kNffOutsideScene);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("objects[0]: its transformed bounding box [-5 -5 -5] to "
                                      "[5 5 5] m reaches outside the domain [0 0 0] to [1 1 1] m"));
}

TEST(AdmissionTest, OutsideTheDomainPrintsTheBoxUnpadded) {
  // A 1.5 m box at the centre of the 1 m domain: out on x only.
  v1::Scene scene = OneObject(R"(}, "box": {"size": {"x": 1.5, "y": 0.2, "z": 0.2}})");
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status st = BuildScene(scene, SceneBuildOptions{}, &setup, &warnings);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("objects[0]: its transformed bounding box [-0.25 0.4 0.4] to "
                                      "[1.25 0.6 0.6] m reaches outside the domain [0 0 0] to [1 1 1] m"));
}

TEST(AdmissionTest, SessionMemoryLimitNamesTheEstimate) {
  v1::Scene scene = OneObject(R"(}, "sphere": {"radius": 0.2})");
  SceneLimits limits;
  limits.max_session_memory = 1 << 20;
  SceneEstimate estimate;
  const Status st = AdmitScene(scene, Meshes(scene), limits, &estimate);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(st.message(), HasSubstr("scene: about " + std::to_string(estimate.bytes()) +
                                      " bytes of memory (estimate: engine "));
  EXPECT_THAT(st.message(), HasSubstr("above the limit 1048576"));
  limits.max_session_memory = estimate.bytes();
  EXPECT_TRUE(AdmitScene(scene, Meshes(scene), limits, nullptr).ok());
}

TEST(AdmissionTest, ObjectWorldBoundsAreTight) {
  // A sphere scaled (1, 0.5, 2) and turned 90 degrees about z: half-extents (0.05, 0.1, 0.2).
  const v1::Scene scene =
      OneObject(R"(, "scaleXyz": {"x": 1, "y": 0.5, "z": 2}, "rotationDeg": {"z": 90}}, "sphere": {"radius": 0.1})");
  SceneEstimate estimate;
  ASSERT_TRUE(EstimateScene(scene, Meshes(scene), &estimate).ok());
  const Eigen::AlignedBox3d& b = estimate.objects[0].bounds;
  EXPECT_NEAR(b.min().x(), 0.45, 1e-12);
  EXPECT_NEAR(b.max().y(), 0.6, 1e-12);
  EXPECT_NEAR(b.max().z(), 0.7, 1e-12);
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

// A mesh collider's field is estimated before it is built, at least what it takes, and a
// memory limit below it refuses the scene before the field is built.
TEST(AdmissionTest, MeshColliderFieldIsEstimatedAtLeastAsBigAsBuilt) {
  v1::Scene scene = OneObject(R"(}, "sphere": {"radius": 0.05})");
  v1::Collider* c = scene.add_colliders();
  c->set_name("cube");
  c->mutable_mesh()->set_data(kCubeObj);
  c->mutable_mesh()->set_format("obj");
  c->mutable_transform()->set_scale(0.3);
  c->mutable_transform()->mutable_translation()->set_x(0.5);
  c->mutable_transform()->mutable_translation()->set_y(0.15);
  c->mutable_transform()->mutable_translation()->set_z(0.5);
  TriMesh cube;
  ASSERT_TRUE(LoadMeshBytes(kCubeObj, "obj", MeshLoadLimits{}, &cube, nullptr).ok());
  const std::vector<TriMesh> colliders{PlaceColliderMesh(*c, cube)};
  SceneEstimate estimate;
  ASSERT_TRUE(AdmitScene(scene, Meshes(scene), SceneLimits{}, &estimate, &colliders).ok());
  SceneSetup setup;
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(scene, SceneBuildOptions{}, &setup, &warnings).ok());
  ASSERT_TRUE(setup.model.colliders[0].distance);
  EXPECT_GE(estimate.collider_bytes, setup.model.colliders[0].distance->bytes());
  SceneLimits small;
  small.max_session_memory = estimate.bytes() - estimate.collider_bytes / 2;
  const Status st = AdmitScene(scene, Meshes(scene), small, nullptr, &colliders);
  EXPECT_EQ(st.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(st.message(), HasSubstr(", colliders " + std::to_string(estimate.collider_bytes)));
}

}  // namespace
}  // namespace mpm
