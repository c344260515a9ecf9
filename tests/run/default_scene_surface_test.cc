// The main job's own scene, scenes/default.json, meshed as a user sees it (FrameBuilder, the
// scene's output settings): the fluid stays one sheet with some droplets, not foam. Prints,
// for every 10th frame, the fluid mesh's components and enclosed volume against the fluid
// particles' volume (sum of V0 J); asserts frames 60 and 120 (issue 22's figures).
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "core/solver.h"
#include "run/frame_builder.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "surface/mesh_measure.h"

namespace mpm {
namespace {

TEST(DefaultSceneSurfaceTest, TheFluidMeshesAsASheetWithSomeDroplets) {
  v1::Scene spec;
  ASSERT_TRUE(LoadSceneFile(std::string(MPM_SCENES_DIR) + "/default.json", &spec).ok());
  SceneSetup scene;
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(spec, SceneBuildOptions{}, &scene, &warnings).ok());
  int fluid = -1;
  for (std::size_t o = 0; o < scene.object_names.size(); ++o)
    if (scene.object_names[o] == "fluid_column") fluid = static_cast<int>(o);
  ASSERT_GE(fluid, 0);
  FrameBuilder builder(scene);
  Workspace ws;
  Frame frame;
  std::printf("frame  vertices  components  mesh volume  particle volume  ratio\n");
  for (int f = 0; f <= 120; ++f) {
    if (f > 0) {
      ASSERT_TRUE(AdvanceFrame(scene.model, &scene.state, &ws).ok());
    }
    if (f % 10 != 0) continue;
    ASSERT_TRUE(builder.Build(scene.state, &frame).ok());
    const MeshMeasure m = Measure(frame.meshes[fluid]);
    const Particles& p = scene.state.particles;
    double volume = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.object[i] == fluid) volume += double(p.vol0[i]) * double(p.j[i]);
    std::printf("%5d  %8zu  %10zu  %11.6f  %15.6f  %5.3f\n", f, frame.meshes[fluid].vertices.size(),
                m.components, m.volume, volume, m.volume / volume);
    if (f == 60) {
      EXPECT_LE(m.components, 100u) << "frame 60";
    }
    if (f == 120) {
      EXPECT_LE(m.components, 10u) << "frame 120";
      EXPECT_NEAR(m.volume / volume, 1, 0.2) << "frame 120";
    }
  }
}

}  // namespace
}  // namespace mpm
