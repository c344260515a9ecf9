// Scenes from JSON run directly on the engine (BuildScene + AdvanceFrame, no session), for the
// physics tests of tests/scene: build, run frames, the particle measures they compare, and the
// determinism checks (thread counts, checkpoints). Link mpm_session (checkpoints).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

#include "core/solver.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "session/checkpoint.h"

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

// x, v, F and Jp of every particle equal, bit for bit.
inline void ExpectSameParticles(const Particles& a, const Particles& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t p = 0; p < a.size(); ++p) {
    ASSERT_EQ(a.x[p], b.x[p]) << p;
    ASSERT_EQ(a.v[p], b.v[p]) << p;
    ASSERT_EQ(a.f[p], b.f[p]) << p;
    ASSERT_EQ(a.jp[p], b.jp[p]) << p;
  }
}

// The scene of `json` run for `frames` frames on 1 and on 2 (or more) OpenMP threads: *one and
// *two, which a deterministic engine makes equal bit for bit.
inline void RunOnOneAndTwoThreads(const std::string& json, int frames, SceneSetup* one,
                                  SceneSetup* two) {
  *one = BuildJson(json);
  *two = BuildJson(json);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  Simulate(one, frames);
  omp_set_num_threads(std::max(2, threads));
  Simulate(two, frames);
  omp_set_num_threads(threads);
}

// What recovery does: *straight runs `before` + `after` frames; *resumed is the scene built
// again with the state decoded from the checkpoint bytes taken after `before`, then runs
// `after` frames. A deterministic engine makes them equal bit for bit.
inline void RunStraightAndResumed(const std::string& json, int before, int after,
                                  SceneSetup* straight, SceneSetup* resumed) {
  *straight = BuildJson(json);
  Simulate(straight, before);
  const std::string checkpoint = EncodeCheckpoint(straight->state);
  Simulate(straight, after);
  *resumed = BuildJson(json);
  ASSERT_TRUE(DecodeCheckpoint(checkpoint, "checkpoint", &resumed->state).ok());
  EXPECT_EQ(resumed->state.frame, before);
  Simulate(resumed, after);
}

}  // namespace mpm::test
