// Each validation rule, with its field path and reason; all problems reported at once.
#include "scene/scene_validation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scene/scene_json.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

v1::Scene Parse(const std::string& json) {
  v1::Scene scene;
  const Status s = ParseSceneJson(json, "test", &scene);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return scene;
}

const char* kValid = R"({"objects": [{"name": "a", "material": "fluid", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
                        "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})";

TEST(SceneValidationTest, MinimalSceneIsValid) {
  EXPECT_TRUE(ValidateScene(Parse(kValid), SceneLimits{}).ok());
}

TEST(SceneValidationTest, ReportsEveryProblemWithItsFieldPath) {
  const v1::Scene scene = Parse(R"({
    "domain": {"resolution": 4, "boundary_cells": 40, "walls": {"friction": -1}},
    "time": {"frame_duration": 0, "fixed": {"dt": 1}},
    "materials": [{"name": "goo", "elastic": {"poisson_ratio": 0.5}}, {"name": "goo", "fluid": {}}],
    "objects": [
      {"name": "a", "material": "fluid", "box": {"size": {"x": 0.1, "y": -1, "z": 0.1}}},
      {"name": "a", "material": "fluid", "sphere": {"radius": 0.1}},
      {"name": "bad name!", "material": "snowy", "sphere": {"radius": 0.1}},
      {"name": "c", "material": "snow"},
      {"name": "d", "material": "fluid", "sphere": {"radius": 0.1}, "sampling": {"mode": "VERTICES", "jitter": 1}},
      {"name": "e", "material": "fluid", "mesh": {"data": "AAAA"}},
      {"name": "f", "material": "elastic", "sphere": {"radius": 0.1},
       "transform": {"scale": 2, "scale_xyz": {"x": 1, "y": 1, "z": 1}},
       "material_overrides": {"fluid": {"bulk_modulus": 10}}}
    ],
    "output": {"mesh_resolution": 8, "iso_level": 1.5, "mesh_smoothing": 101,
               "surface": {"radius": 9, "iso": 0, "resolution": 64}}
  })");
  const Status s = ValidateScene(scene, SceneLimits{});
  ASSERT_EQ(s.code(), StatusCode::kInvalidArgument);
  const std::string& m = s.message();
  for (const char* expected : {
           "domain.resolution: 4 is below the minimum 8",
           "domain.boundary_cells: 40 is outside [1, 16]",
           "domain.walls.friction: -1 is outside [0, 10]",
           "time.frame_duration: 0 is outside (0, 10]",
           "time.fixed.dt: 1 is outside (0, 0.0083",
           "materials[0].elastic.poisson_ratio: 0.5 is outside [0, 0.5)",
           "materials[1].name: \"goo\" is defined twice",
           "objects[0].box.size.y: -1 must be > 0",
           "objects[1].name: \"a\" is used by an earlier object",
           "objects[2].name: \"bad name!\" must be 1 to 64 of",
           "objects[2].material: unknown material \"snowy\"",
           "objects[3]: needs a shape: one of mesh, box, sphere, cylinder",
           "objects[4].sampling.mode: VERTICES needs a mesh shape",
           "objects[4].sampling.jitter: 1 is outside [0, 1)",
           "objects[5].mesh.format: is required with data",
           "objects[6].transform: give scale or scale_xyz, not both",
           "objects[6].material_overrides: model differs from material \"elastic\"",
           "output.mesh_resolution: 8 is outside [16, 1024]",
           "output.iso_level: 1.5 is outside (0, 1)",
           "output.mesh_smoothing: 101 is outside [0, 100]",
           "output.surface.radius: 9 is outside [0.5, 4]",
           "output.surface.iso: 0 is outside (0, 1)",
           "output.surface.resolution: is 64 but output.mesh_resolution is 8: set one of them",
       })
    EXPECT_THAT(m, HasSubstr(expected));
  EXPECT_THAT(m, Not(HasSubstr("objects[0].name")));
  EXPECT_THAT(m, Not(HasSubstr("materials[1].fluid")));
}

TEST(SceneValidationTest, FitProblemsNameTheirFields) {
  const v1::Scene scene = Parse(R"({"objects": [
      {"name": "a", "material": "fluid", "mesh": {"path": "m.obj"},
       "transform": {"scale": 2, "fit": {"size": 0}}},
      {"name": "b", "material": "fluid", "sphere": {"radius": 0.1}, "transform": {"fit": {"size": 1}}},
      {"name": "c", "material": "fluid", "mesh": {"path": "m.obj"},
       "transform": {"fit": {"size": 1, "size_xyz": {"x": 1, "y": -2, "z": 1}}}},
      {"name": "d", "material": "fluid", "mesh": {"path": "m.obj"}, "transform": {"fit": {}}}
    ]})");
  const Status s = ValidateScene(scene, SceneLimits{});
  ASSERT_EQ(s.code(), StatusCode::kInvalidArgument);
  for (const char* expected : {
           "objects[0].transform.fit: not with scale or scale_xyz: fit sets the scale",
           "objects[0].transform.fit.size: 0 must be > 0",
           "objects[1].transform.fit: needs a mesh shape (box, sphere and cylinder are sized in "
           "metres)",
           "objects[2].transform.fit: give size or size_xyz, not both",
           "objects[2].transform.fit.size_xyz.y: -2 must be > 0",
           "objects[3].transform.fit: needs size or size_xyz",
       })
    EXPECT_THAT(s.message(), HasSubstr(expected));
  EXPECT_THAT(s.message(), Not(HasSubstr("objects[1].transform.fit.size")));
}

TEST(SceneValidationTest, LimitsAreResourceExhaustedAndNameTheLimit) {
  v1::Scene scene = Parse(kValid);
  scene.mutable_domain()->set_resolution(4096);
  scene.mutable_time()->set_frames(200000);
  const Status s = ValidateScene(scene, SceneLimits{});
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("domain.resolution: 4096 is above the limit 1024"));
  EXPECT_THAT(s.message(), HasSubstr("time.frames: 200000 is above the limit 100000"));
  SceneLimits small;
  small.max_mesh_bytes = 3;
  scene = Parse(kValid);
  scene.mutable_objects(0)->mutable_mesh()->set_data("four");
  scene.mutable_objects(0)->mutable_mesh()->set_format("obj");
  EXPECT_THAT(ValidateScene(scene, small).message(),
              HasSubstr("4 bytes of embedded meshes is above the limit 3"));
}

TEST(SceneValidationTest, SceneNeedsAnObject) {
  const Status s = ValidateScene(v1::Scene(), SceneLimits{});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("objects: a scene needs at least one object"));
}

TEST(SceneValidationTest, SceneMaterialsReplaceSeedOnesByName) {
  const v1::Scene scene = Parse(R"({"materials": [{"name": "snow", "snow": {"hardening": 5}}],
      "objects": [{"name": "a", "material": "snow", "sphere": {"radius": 0.1},
                   "material_overrides": {"snow": {"theta_c": 0.05}}}]})");
  EXPECT_TRUE(ValidateScene(scene, SceneLimits{}).ok());
}

// proto3 enums are open: JSON numbers and the wire carry any value. Each enum field of the
// scene is checked on its own, with its path and its enum's name.
TEST(SceneValidationTest, EveryEnumFieldRefusesUnknownValues) {
  const std::pair<const char*, const char*> cases[] = {
      {R"("domain": {"walls": {"behavior": 7}})", "domain.walls.behavior: 7 is not a known WallBehavior"},
      {R"("domain": {"faces": {"x_min": {"behavior": 4}}})", "domain.faces.x_min.behavior: 4 is not a known WallBehavior"},
      {R"("domain": {"faces": {"x_max": {"behavior": 77}}})", "domain.faces.x_max.behavior: 77 is not a known WallBehavior"},
      {R"("domain": {"faces": {"y_min": {"behavior": -1}}})", "domain.faces.y_min.behavior: -1 is not a known WallBehavior"},
      {R"("domain": {"faces": {"y_max": {"behavior": 5}}})", "domain.faces.y_max.behavior: 5 is not a known WallBehavior"},
      {R"("domain": {"faces": {"z_min": {"behavior": 6}}})", "domain.faces.z_min.behavior: 6 is not a known WallBehavior"},
      {R"("domain": {"faces": {"z_max": {"behavior": 2147483647}}})",
       "domain.faces.z_max.behavior: 2147483647 is not a known WallBehavior"},
      {R"("output": {"attributes": ["VELOCITY", 99]})", "output.attributes[1]: 99 is not a known Attribute"},
      {R"("output": {"attributes": [99]})", "output.attributes[0]: 99 is not a known Attribute"},
  };
  for (const auto& [json, expected] : cases) {
    SCOPED_TRACE(json);
    std::string text = kValid;
    text.insert(1, std::string(json) + ", ");
    const v1::Scene scene = Parse(text);
    const Status s = ValidateScene(scene, SceneLimits{});
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message(), expected);
    EXPECT_EQ(ValidateSceneEnums(scene).message(), expected);
  }
  v1::Scene scene = Parse(kValid);
  scene.mutable_objects(0)->mutable_sampling()->set_mode(static_cast<v1::Sampling::Mode>(9));
  EXPECT_EQ(ValidateScene(scene, SceneLimits{}).message(),
            "objects[0].sampling.mode: 9 is not a known Mode");
  // Every value the enums define is accepted.
  scene = Parse(R"({"domain": {"walls": {"behavior": "STICKY"}, "faces": {"y_min": {"behavior": 2}}},
      "output": {"attributes": ["VELOCITY", "MATERIAL", "OBJECT"]},
      "objects": [{"name": "a", "material": "fluid", "sphere": {"radius": 0.1}, "sampling": {"mode": 2},
                   "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})");
  EXPECT_TRUE(ValidateScene(scene, SceneLimits{}).ok()) << ValidateScene(scene, SceneLimits{}).ToString();
  EXPECT_TRUE(ValidateSceneEnums(scene).ok());
}

// Echoed names are capped (base/message_text.h); numbers holding integers print as integers.
TEST(SceneValidationTest, EchoedValuesAreCappedAndIntegersExact) {
  v1::Scene scene = Parse(kValid);
  scene.mutable_objects(0)->set_name(std::string(100000, 'n'));
  scene.mutable_objects(0)->set_material(std::string(5000, 'm'));
  Status s = ValidateScene(scene, SceneLimits{});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("objects[0].name: \"" + std::string(64, 'n') +
                                         "... (100000 characters)\" must be 1 to 64 of"));
  EXPECT_THAT(s.message(), HasSubstr("objects[0].material: unknown material \"" +
                                         std::string(64, 'm') + "... (5000 characters)\""));
  EXPECT_LT(s.message().size(), 400u);

  scene = Parse(kValid);
  scene.mutable_domain()->set_resolution(4294967295u);
  scene.mutable_time()->set_frames(4000000000u);
  SceneLimits limits;
  limits.max_resolution = 4000000000u;
  s = ValidateScene(scene, limits);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("domain.resolution: 4294967295 is above the limit 4000000000"));
  EXPECT_THAT(s.message(), HasSubstr("time.frames: 4000000000 is above the limit 100000"));
  EXPECT_THAT(s.message(), Not(HasSubstr("e+")));
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

TEST(SceneValidationTest, ColliderProblemsNameTheirFields) {
  const v1::Scene scene = Parse(R"({
    "objects": [{"name": "a", "material": "fluid", "sphere": {"radius": 0.1},
                 "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}],
    "colliders": [
      {"name": "a", "sphere": {"radius": -1}},
      {"name": "floor", "plane": {"normal": {}}, "transform": {"scale": 2}},
      {"name": "nothing"},
      {"name": "egg", "sphere": {"radius": 0.1}, "transform": {"scale_xyz": {"x": 1, "y": 2, "z": 1}}},
      {"name": "can", "cylinder": {"radius": 0.1, "height": -0.2}, "friction": 11,
       "transform": {"scale_xyz": {"x": 1, "y": 2, "z": 3}}},
      {"name": "paddle", "box": {"size": {"x": 0.1, "y": 0.1, "z": 0.1}},
       "motion": {"velocity": {"x": 1},
                  "keyframes": [{"time": 1}, {"time": 0.5}, {"time": -1}]}},
      {"name": "rock", "mesh": {"data": "AAAA"}, "behavior": 9}
    ]
  })");
  const Status s = ValidateScene(scene, SceneLimits{});
  ASSERT_EQ(s.code(), StatusCode::kInvalidArgument);
  for (const char* expected : {
           "colliders[0].name: \"a\" is used by an object or an earlier collider",
           "colliders[0].sphere.radius: -1 must be > 0",
           "colliders[1].plane.normal: must not be zero",
           "colliders[1].transform: a plane takes no scale",
           "colliders[2]: needs a shape: one of plane, box, sphere, cylinder, mesh",
           "colliders[3].transform.scale_xyz: a sphere collider takes a uniform scale only",
           "colliders[4].cylinder.height: -0.2 must be > 0",
           "colliders[4].friction: 11 is outside [0, 10]",
           "colliders[4].transform.scale_xyz: a cylinder collider needs equal x and z scales",
           "colliders[5].motion: give velocity / angular_velocity or keyframes, not both",
           "colliders[5].motion.keyframes[1].time: 0.5 is not after the previous key's 1",
           "colliders[5].motion.keyframes[2].time: -1 must be >= 0",
           "colliders[6].mesh.format: is required with data",
           "colliders[6].behavior: 9 is not a known WallBehavior"})
    EXPECT_THAT(s.message(), HasSubstr(expected));
}

TEST(SceneValidationTest, CollidersAboveTheLimitAreResourceExhausted) {
  v1::Scene scene = Parse(kValid);
  for (int i = 0; i < 3; ++i) {
    v1::Collider* c = scene.add_colliders();
    c->set_name("c" + std::to_string(i));
    c->mutable_sphere()->set_radius(0.1);
  }
  SceneLimits limits;
  limits.max_colliders = 2;
  const Status s = ValidateScene(scene, limits);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("colliders: 3 colliders is above the limit 2"));
}

}  // namespace
}  // namespace mpm

namespace mpm {
namespace {

TEST(SceneValidationTest, NewMaterialModelsNameTheirBadFields) {
  const v1::Scene scene = Parse(R"({
    "materials": [{"name": "s", "sand": {"friction_angle_deg": 0, "cohesion": -1, "poisson_ratio": 0.6}},
                  {"name": "p", "plasticine": {"yield_stress": 0, "hardening": -5}},
                  {"name": "n", "neo_hookean": {"youngs_modulus": -1}},
                  {"name": "h", "fluid": {"viscosity": -0.1}},
                  {"name": "x", "sand": {"friction_angle_deg": 85}}],
    "objects": [{"name": "a", "material": "sand", "sphere": {"radius": 0.1},
                 "material_overrides": {"plasticine": {"yield_stress": 10}}},
                {"name": "b", "material": "neo_hookean", "sphere": {"radius": 0.1},
                 "material_overrides": {"neo_hookean": {"poisson_ratio": 0.5}}}]
  })");
  const Status s = ValidateScene(scene, SceneLimits{});
  ASSERT_EQ(s.code(), StatusCode::kInvalidArgument);
  for (const char* expected : {
           "materials[0].sand.friction_angle_deg: 0 is outside (0, 80]",
           "materials[0].sand.cohesion: -1 must be >= 0",
           "materials[0].sand.poisson_ratio: 0.6 is outside [0, 0.5)",
           "materials[1].plasticine.yield_stress: 0 must be > 0",
           "materials[1].plasticine.hardening: -5 must be >= 0",
           "materials[2].neo_hookean.youngs_modulus: -1 must be > 0",
           "materials[3].fluid.viscosity: -0.1 is outside [0, 1000000]",
           "materials[4].sand.friction_angle_deg: 85 is outside (0, 80]",
           "objects[0].material_overrides: model differs from material \"sand\"",
           "objects[1].material_overrides.neo_hookean.poisson_ratio: 0.5 is outside [0, 0.5)",
       })
    EXPECT_THAT(s.message(), HasSubstr(expected));
}

TEST(SceneValidationTest, TheNewModelsExistByName) {
  EXPECT_TRUE(ValidateScene(Parse(R"({"objects": [
      {"name": "a", "material": "sand", "sphere": {"radius": 0.1}},
      {"name": "b", "material": "plasticine", "sphere": {"radius": 0.1},
       "material_overrides": {"plasticine": {"yield_stress": 5}}},
      {"name": "c", "material": "neo_hookean", "sphere": {"radius": 0.1}}]})"),
                            SceneLimits{}).ok());
}

}  // namespace
}  // namespace mpm
