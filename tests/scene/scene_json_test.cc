// Scene files: JSON <-> proto, and parse errors that name the field.
#include "scene/scene_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <google/protobuf/util/message_differencer.h>

namespace mpm {
namespace {

using ::testing::HasSubstr;

TEST(SceneJsonTest, RoundTripsThroughJson) {
  v1::Scene scene;
  scene.set_name("round trip");
  scene.mutable_domain()->set_resolution(64);
  scene.mutable_domain()->mutable_faces()->mutable_y_min()->set_behavior(v1::STICKY);
  scene.mutable_time()->mutable_cfl()->set_cfl(0.4);
  v1::Object* o = scene.add_objects();
  o->set_name("ball");
  o->set_material("elastic");
  o->mutable_sphere()->set_radius(0.1);
  o->mutable_transform()->set_scale(2);
  o->mutable_sampling()->set_mode(v1::Sampling::SURFACE);
  o->mutable_mesh();  // switches the oneof: the mesh wins
  o->mutable_mesh()->set_data(std::string("v 0 0 0\0binary", 14));
  o->mutable_mesh()->set_format("obj");
  scene.set_seed(42);
  const std::string json = SceneToJson(scene);
  EXPECT_THAT(json, HasSubstr("\"resolution\": 64"));
  EXPECT_THAT(json, HasSubstr("\"behavior\": \"STICKY\""));
  v1::Scene back;
  ASSERT_TRUE(ParseSceneJson(json, "test", &back).ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(scene, back));
}

TEST(SceneJsonTest, UnknownFieldIsAnErrorNamingIt) {
  v1::Scene scene;
  const Status s = ParseSceneJson(R"({"objects": [{"name": "a", "colour": "red"}]})", "x.json", &scene);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("x.json"));
  EXPECT_THAT(s.message(), HasSubstr("colour"));
}

TEST(SceneJsonTest, BadValueNamesTheFieldPath) {
  v1::Scene scene;
  const Status s = ParseSceneJson(R"({"domain": {"resolution": -5}})", "x.json", &scene);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("domain.resolution"));
}

TEST(SceneJsonTest, MalformedJsonAndMissingFileAreClearErrors) {
  v1::Scene scene;
  EXPECT_EQ(ParseSceneJson("{not json", "x.json", &scene).code(), StatusCode::kInvalidArgument);
  const Status s = LoadSceneFile("/nonexistent/scene.json", &scene);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("/nonexistent/scene.json"));
}

TEST(SceneJsonTest, EveryExampleSceneParses) {
  for (const char* file : {"seed.json", "seed-volume.json", "default.json", "dam-break.json",
                           "snowball-wall.json", "jelly-cubes.json", "dam-obstacle.json",
                           "paddle.json", "ramp.json", "sandcastle.json", "clay.json",
                           "honey.json"}) {
    v1::Scene scene;
    const Status s = LoadSceneFile(std::string(MPM_SCENES_DIR) + "/" + file, &scene);
    EXPECT_TRUE(s.ok()) << file << ": " << s.ToString();
    EXPECT_GT(scene.objects_size(), 0) << file;
  }
}

}  // namespace
}  // namespace mpm
