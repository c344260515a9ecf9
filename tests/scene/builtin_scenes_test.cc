// The built-in scenes, and the whole 300-frame seed animation in float32.
#include "scene/builtin_scenes.h"

#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/diagnostics.h"
#include "core/solver.h"
#include "core/validation.h"

namespace mpm {
namespace {

std::string MeshDir() { return SeedMeshDir(""); }

bool HaveSeedMeshes() {
  return std::filesystem::exists(MeshDir() + "/bunny.obj") &&
         std::filesystem::exists(MeshDir() + "/spot.obj") &&
         std::filesystem::exists(MeshDir() + "/armadillo.obj");
}

#define REQUIRE_SEED_MESHES()                                                            \
  if (!HaveSeedMeshes())                                                                 \
  GTEST_SKIP() << "seed meshes not found in " << MeshDir()                               \
               << " (set MPM_MESH_DIR to the folder with bunny.obj, spot.obj, armadillo.obj)"

TEST(SeedSceneTest, LoadsOneParticlePerVertexPlacedAsTheSeed) {
  REQUIRE_SEED_MESHES();
  SceneSetup seed;
  ASSERT_TRUE(SeedScene(MeshDir(), &seed).ok());
  ASSERT_TRUE(ValidateModel(seed.model).ok());
  ASSERT_TRUE(ValidateState(seed.model, seed.state).ok());
  const auto stats = ComputeObjectStats(seed.state, 3);
  EXPECT_EQ(stats[0].particles, 35947u);
  EXPECT_EQ(stats[1].particles, 2930u);
  EXPECT_EQ(stats[2].particles, 2502u);
  EXPECT_EQ(seed.state.particles.size(), 41379u);
  // p_vol = (dx / 2)^3 and rho = 1, as the seed.
  EXPECT_FLOAT_EQ(seed.state.particles.vol0[0], std::pow(1.0f / 256, 3.0f));
  EXPECT_FLOAT_EQ(seed.state.particles.mass[0], seed.state.particles.vol0[0]);
  // The first bunny vertex (-0.037830, 0.127940, 0.004475) * 1.5 + (0.5, 0.2, 0.5).
  EXPECT_NEAR(seed.state.particles.x[0](0), 0.5 - 1.5 * 0.037830, 1e-6);
  EXPECT_NEAR(seed.state.particles.x[0](1), 0.2 + 1.5 * 0.127940, 1e-6);
  EXPECT_EQ(seed.object_names, (std::vector<std::string>{"bunny", "spot", "armadillo"}));
}

TEST(SeedSceneTest, MissingMeshDirectoryIsAClearError) {
  SceneSetup seed;
  const Status s = SeedScene("/nonexistent/meshes", &seed);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("/nonexistent/meshes/bunny.obj"), std::string::npos);
  EXPECT_NE(s.message().find("MPM_MESH_DIR"), std::string::npos);
}

// A float32 port of the seed multiplies the fluid's F up to ~7e8 and feeds 0/0 into its Jp from
// frame ~45. Here every quantity stays finite for all 300 frames, the fluid keeps F = I, and
// the three objects end up resting on the floor.
TEST(SeedSceneTest, AllThreeHundredFramesStayFiniteInFloat32) {
  REQUIRE_SEED_MESHES();
  SceneSetup seed;
  ASSERT_TRUE(SeedScene(MeshDir(), &seed).ok());
  const auto start = ComputeObjectStats(seed.state, 3);
  Workspace ws;
  for (int f = 0; f < 300; ++f) {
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

TEST(DefaultSceneTest, IsValidAndSelfContained) {
  const SceneSetup scene = DefaultScene();
  EXPECT_TRUE(ValidateModel(scene.model).ok());
  EXPECT_TRUE(ValidateState(scene.model, scene.state).ok());
  EXPECT_EQ(scene.object_names.size(), 3u);
  const auto stats = ComputeObjectStats(scene.state, 3);
  for (const auto& o : stats) EXPECT_GT(o.particles, 1000u);
}

TEST(DamBreakTest, HasTheRequestedParticleCount) {
  const SceneSetup scene = DamBreak({8, 16, 4}, 64);
  EXPECT_EQ(scene.state.particles.size(), 8u * 16u * 4u);
  EXPECT_TRUE(ValidateState(scene.model, scene.state).ok());
}

}  // namespace
}  // namespace mpm
