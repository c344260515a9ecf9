// Scenes from JSON run directly on the engine (BuildScene + AdvanceFrame, no session), for the
// physics tests of tests/scene: build, run frames, and the particle measures they compare.
#pragma once

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/solver.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"

namespace mpm::test {

// The seed meshes' folder: $MPM_MESH_DIR, else ../shared/meshes.
inline std::string MeshDir() {
  const char* env = std::getenv("MPM_MESH_DIR");
  return env && *env ? env : "../shared/meshes";
}

// The scene of `json` built with the seed meshes on the mesh path; fails the test on an error.
inline SceneSetup BuildJson(const std::string& json, std::vector<std::string>* warnings = nullptr) {
  v1::Scene scene;
  const Status parsed = ParseSceneJson(json, "test", &scene);
  EXPECT_TRUE(parsed.ok()) << parsed.ToString();
  std::vector<std::string> w;
  SceneSetup setup;
  SceneBuildOptions options;
  options.mesh_path = {MeshDir()};
  const Status built = BuildScene(scene, options, &setup, warnings ? warnings : &w);
  EXPECT_TRUE(built.ok()) << built.ToString();
  return setup;
}

// Runs `frames` frames; fails the test on a solver error.
inline void Simulate(SceneSetup* setup, int frames, Workspace* ws) {
  for (int f = 0; f < frames; ++f) {
    const Status s = AdvanceFrame(setup->model, &setup->state, ws);
    ASSERT_TRUE(s.ok()) << s.ToString();
  }
}
inline void Simulate(SceneSetup* setup, int frames) {
  Workspace ws;
  Simulate(setup, frames, &ws);
}

inline Vec3d MeanPosition(const Particles& ps) {
  Vec3d sum = Vec3d::Zero();
  for (const Vec3& x : ps.x) sum += x.cast<double>();
  return sum / double(ps.size());
}
inline Vec3d MeanVelocity(const Particles& ps) {
  Vec3d sum = Vec3d::Zero();
  for (const Vec3& v : ps.v) sum += v.cast<double>();
  return sum / double(ps.size());
}

}  // namespace mpm::test
