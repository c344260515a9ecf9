// The frame loop: frames equal a direct AdvanceFrame run bit for bit, with the substeps, wall
// times and checkpoint cadence it reports; the callback stops it; a resumed run skips the
// frame it has; an interrupt answering true at any of its checks (before frames, between
// substeps, inside meshing) ends the run CANCELLED right there, with no further frame.
#include "run/runner.h"

#include <vector>

#include <gtest/gtest.h>

#include "core/solver.h"
#include "scene/scene_builder.h"
#include "support/counting_interrupt.h"
#include "support/test_scenes.h"

namespace mpm {
namespace {

SceneSetup Build(const test::SceneSpec& spec) {
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status s = BuildScene(test::MakeScene(spec), SceneBuildOptions{}, &setup, &warnings);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return setup;
}

test::SceneSpec MeshedTwoBoxes() {
  test::SceneSpec spec = test::TwoBoxes();
  spec.attributes = {v1::Output::VELOCITY, v1::Output::OBJECT};
  spec.meshing = true;
  return spec;
}

// Positions (scene order, float32) of frames 0 .. last of a plain AdvanceFrame loop.
std::vector<std::vector<float>> DirectPositions(const test::SceneSpec& spec, int last,
                                                std::vector<std::int64_t>* substeps) {
  SceneSetup s = Build(spec);
  Workspace ws;
  std::vector<std::vector<float>> out;
  for (int f = 0; f <= last; ++f) {
    if (f > 0) {
      EXPECT_TRUE(AdvanceFrame(s.model, &s.state, &ws).ok());
    }
    const Particles& p = s.state.particles;
    std::vector<float> x(3 * p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int a = 0; a < 3; ++a) x[3 * p.id[i] + a] = static_cast<float>(p.x[i][a]);
    out.push_back(std::move(x));
    substeps->push_back(s.state.substep);
  }
  return out;
}

TEST(RunnerTest, FramesAreTheEnginesBitForBit) {
  std::vector<std::int64_t> substeps;
  const auto direct = DirectPositions(MeshedTwoBoxes(), 5, &substeps);
  SceneSetup scene = Build(MeshedTwoBoxes());
  RunnerOptions options;
  options.last_frame = 5;
  std::vector<FrameReport> reports;
  const RunResult run = RunFrames(&scene, options, [&](const FrameReport& r) {
    reports.push_back(r);
    EXPECT_EQ(r.state, &scene.state);
    return true;
  });
  EXPECT_EQ(run.end, RunEnd::kLastFrame);
  EXPECT_TRUE(run.status.ok());
  EXPECT_EQ(run.frame, 5);
  EXPECT_EQ(scene.state.frame, 5);
  ASSERT_EQ(reports.size(), 6u);
  for (int f = 0; f <= 5; ++f) {
    const FrameReport& r = reports[f];
    EXPECT_EQ(r.frame->index, f);
    EXPECT_EQ(r.frame->positions, direct[f]) << "frame " << f;
    EXPECT_EQ(r.frame->substeps, substeps[f]);
    EXPECT_EQ(r.frame->velocities.size(), r.frame->positions.size());
    EXPECT_EQ(r.frame->meshes.size(), 2u);
    EXPECT_TRUE(r.frame->checksummed);
    EXPECT_EQ(r.advanced, f > 0);
    EXPECT_EQ(r.substeps, f > 0 ? substeps[f] - substeps[f - 1] : 0);
    EXPECT_EQ(r.advance_seconds > 0, f > 0);
    EXPECT_FALSE(r.checkpoint_due);
    if (f > 0) {
      EXPECT_NE(r.frame, reports[f - 1].frame);  // a new Frame each time
    }
  }
}

TEST(RunnerTest, CallbackStopsTheRunAfterItsFrame) {
  SceneSetup scene = Build(test::TwoBoxes());
  RunnerOptions options;
  options.last_frame = 8;
  std::vector<std::int64_t> seen;
  const RunResult run = RunFrames(&scene, options, [&](const FrameReport& r) {
    seen.push_back(r.frame->index);
    return r.frame->index < 2;
  });
  EXPECT_EQ(run.end, RunEnd::kStopped);
  EXPECT_EQ(run.frame, 2);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(scene.state.frame, 2);
}

TEST(RunnerTest, SkipFirstFrameStartsWithTheNextAndCheckpointsFollowTheCadence) {
  SceneSetup scene = Build(test::TwoBoxes());
  RunnerOptions options;
  options.last_frame = 8;
  options.skip_first_frame = true;
  options.checkpoint_every = 3;
  std::vector<std::int64_t> seen, due;
  const RunResult run = RunFrames(&scene, options, [&](const FrameReport& r) {
    seen.push_back(r.frame->index);
    if (r.checkpoint_due) due.push_back(r.frame->index);
    return true;
  });
  EXPECT_EQ(run.end, RunEnd::kLastFrame);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(due, (std::vector<std::int64_t>{3, 6}));  // never frame 0 nor the last frame
  // The last frame on a multiple of the cadence is no checkpoint either; 0: never.
  for (int every : {4, 0}) {
    SceneSetup again = Build(test::TwoBoxes());
    options.skip_first_frame = false;
    options.checkpoint_every = every;
    due.clear();
    RunFrames(&again, options, [&](const FrameReport& r) {
      if (r.checkpoint_due) due.push_back(r.frame->index);
      return true;
    });
    EXPECT_EQ(due, every == 4 ? std::vector<std::int64_t>{4} : std::vector<std::int64_t>{});
  }
}

TEST(RunnerTest, InterruptAtItsKthCheckEndsTheRunThere) {
  constexpr int kLast = 2;
  SceneSetup plain = Build(MeshedTwoBoxes());
  RunnerOptions options;
  options.last_frame = kLast;
  std::vector<std::shared_ptr<const Frame>> reference;
  RunFrames(&plain, options, [&](const FrameReport& r) {
    reference.push_back(r.frame);
    return true;
  });

  // Never true: the same frames; calls[f] = checks made when frame f was handed over.
  test::CountingInterrupt never;
  options.cancelled = never.Fn();
  SceneSetup checked = Build(MeshedTwoBoxes());
  std::vector<int> calls;
  std::vector<std::int64_t> substeps;
  RunFrames(&checked, options, [&](const FrameReport& r) {
    const Frame& want = *reference[r.frame->index];
    EXPECT_EQ(r.frame->positions, want.positions);
    for (int o = 0; o < 2; ++o) EXPECT_EQ(r.frame->meshes[o].vertices, want.meshes[o].vertices);
    calls.push_back(never.calls);
    substeps.push_back(r.substeps);
    return true;
  });
  ASSERT_EQ(calls.size(), std::size_t(kLast + 1));
  // One check before the run, one before each advance, one per substep; the rest are the
  // mesher's: per object one before it and one for each of its 5 slabbed passes (splat 2: the
  // particles in runs of 2^18 and the sum over blocks; resample 1, marching cubes 2; one slab
  // or run each at this size).
  constexpr int kMesherChecks = 2 * (1 + 5);
  EXPECT_EQ(calls[0], 1 + kMesherChecks);
  for (int f = 1; f <= kLast; ++f)
    EXPECT_EQ(calls[f] - calls[f - 1], 1 + substeps[f] + kMesherChecks) << "frame " << f;
  EXPECT_EQ(never.calls, calls.back());

  for (int k = 1; k <= never.calls; ++k) {
    test::CountingInterrupt at(k);
    options.cancelled = at.Fn();
    SceneSetup scene = Build(MeshedTwoBoxes());
    std::int64_t produced = 0;
    const RunResult run = RunFrames(&scene, options, [&](const FrameReport& r) {
      EXPECT_EQ(r.frame->positions, reference[r.frame->index]->positions);
      ++produced;
      return true;
    });
    // Frames whose checks all came before call k were produced; no other.
    std::int64_t expected = 0;
    while (expected <= kLast && calls[expected] < k) ++expected;
    EXPECT_EQ(run.end, RunEnd::kCancelled) << "check " << k;
    EXPECT_EQ(run.status.code(), StatusCode::kCancelled);
    EXPECT_EQ(at.calls, k);
    EXPECT_EQ(produced, expected) << "check " << k;
    EXPECT_EQ(run.frame, expected);
  }
}

TEST(RunnerTest, EngineFailureNamesTheFrame) {
  test::SceneSpec spec;
  spec.boxes[0].vy = 1e9;  // runs away in the first substep
  spec.fixed_dt = true;
  SceneSetup scene = Build(spec);
  RunnerOptions options;
  options.last_frame = 3;
  int produced = 0;
  const RunResult run = RunFrames(&scene, options, [&](const FrameReport&) { return ++produced; });
  EXPECT_EQ(run.end, RunEnd::kFailed);
  EXPECT_EQ(run.status.code(), StatusCode::kAborted);
  EXPECT_EQ(run.frame, 1);
  EXPECT_EQ(produced, 1);
}

// The memory held (particle arrays, workspace, the frame) is reported with each frame; past
// max_memory_bytes the run ends RESOURCE_EXHAUSTED after handing over the frame that crossed it.
TEST(RunnerTest, MemoryLimitEndsTheRunOnceTheFrameIsHandedOver) {
  SceneSetup scene = Build(test::TwoBoxes());
  const std::size_t n = scene.state.particles.size();
  RunnerOptions options;
  options.last_frame = 3;
  std::vector<std::size_t> held;
  RunResult r = RunFrames(&scene, options, [&](const FrameReport& f) {
    held.push_back(f.memory_bytes);
    return true;
  });
  ASSERT_EQ(r.end, RunEnd::kLastFrame);
  ASSERT_EQ(held.size(), 4u);
  // At least the particles' own arrays (x, v, C, F, ...) and the frame's positions; frame 0 is
  // built before any substep, so the grid comes with frame 1.
  const std::size_t per_particle = sizeof(Vec3) * 2 + sizeof(Mat3) * 2 + sizeof(Real) * 4 + 2 + 2 + 4;
  EXPECT_GE(held[0], n * (per_particle + 12));
  EXPECT_GT(held[1], held[0]);

  SceneSetup again = Build(test::TwoBoxes());
  options.max_memory_bytes = held[0];  // frame 0 fits; frame 1 (with the grid) does not
  int frames = 0;
  r = RunFrames(&again, options, [&](const FrameReport&) { return ++frames, true; });
  EXPECT_EQ(r.end, RunEnd::kFailed);
  EXPECT_EQ(r.status.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(r.frame, 2);  // the frame not produced
  EXPECT_EQ(frames, 2);   // frames 0 and 1 were handed over
  EXPECT_EQ(r.status.message(), "memory: the run holds " + std::to_string(held[1]) +
                                    " bytes (particles, grid, one frame), above the limit " +
                                    std::to_string(held[0]));
}

}  // namespace
}  // namespace mpm
