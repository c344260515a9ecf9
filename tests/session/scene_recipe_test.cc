// Sessions created from a SceneRecipe (session/scene_recipe.h): admission on the session's
// thread at once (a refusal within the wait is Create's answer, a later one ends the session
// FAILED), BUILDING in a run slot under limits.threads, watchable, pausable, cancellable and
// deletable while building, warnings from both steps, and the run after the build.
#include <omp.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base/log.h"
#include "scene/scene_builder.h"
#include "session/session_manager.h"
#include "support/test_scenes.h"

namespace mpm {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using test::MakeScene;
using test::SceneSpec;

const std::string kOwner = "alice";

// A gate a recipe step waits at until the test opens it.
struct Gate {
  std::atomic<bool> open{false};
  void Wait() const {
    while (!open) std::this_thread::sleep_for(1ms);
  }
};

// A two-box scene of `frames` frames built for real; its plan is the same scene's Plan.
struct Scene {
  SceneSetup plan, built;
  explicit Scene(unsigned frames = 2) {
    SceneSpec spec = test::TwoBoxes();
    spec.frames = frames;
    SceneBuilder builder(MakeScene(spec), SceneBuildOptions{});
    std::vector<std::string> warnings;
    EXPECT_TRUE(builder.Plan().ok());
    plan = builder.plan();
    EXPECT_TRUE(builder.Admit(&warnings).ok());
    EXPECT_TRUE(builder.Sample(&built, &warnings).ok());
  }
};

class SceneRecipeTest : public ::testing::Test {
 protected:
  SceneRecipeTest() { SetLogLevel(LogLevel::kError); }

  void Start(SessionLimits limits = {}) {
    if (limits.threads == 0) limits.threads = 1;
    store_ = std::make_unique<FrameStore>(64 << 20);
    manager_ = std::make_unique<SessionManager>(limits, store_.get());
  }

  // A recipe whose admit and build each wait at their gate (null: none); the build polls
  // `cancelled` every millisecond while it waits, counting the polls that returned.
  SceneRecipe GatedRecipe(const Scene& scene, const Gate* admit_gate, const Gate* build_gate,
                          Status refusal = Status::Ok()) {
    SceneRecipe r;
    r.plan = scene.plan;
    r.admit = [admit_gate, refusal](std::vector<std::string>* warnings) {
      if (admit_gate) admit_gate->Wait();
      warnings->push_back("objects[0].mesh: admitted with a note");
      return refusal;
    };
    r.build = [this, build_gate, built = scene.built](const CancelFn& cancelled, SceneSetup* setup,
                                                      std::vector<std::string>* warnings) {
      build_threads_ = omp_get_max_threads();
      while (build_gate && !build_gate->open) {
        if (cancelled()) return Status(StatusCode::kCancelled, "sampling interrupted");
        ++polls_;
        std::this_thread::sleep_for(1ms);
      }
      *setup = built;
      warnings->push_back("objects[1].mesh: sampled with a note");
      return Status::Ok();
    };
    return r;
  }

  Status Create(SceneRecipe recipe, std::chrono::milliseconds wait, SessionInfo* info,
                bool paused = false) {
    return manager_->Create(kOwner, {}, "recipe", std::move(recipe), paused, wait, info);
  }

  SessionInfo WaitUntil(const std::string& id, const std::function<bool(const SessionInfo&)>& done) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    SessionInfo info;
    EXPECT_TRUE(manager_->Get(kOwner, id, &info).ok());
    while (!done(info) && std::chrono::steady_clock::now() < deadline)
      if (!manager_->WaitForChange(kOwner, id, info.version, deadline, &info).ok()) break;
    EXPECT_TRUE(done(info)) << id << " stayed " << SessionStateName(info.state);
    return info;
  }
  SessionInfo WaitState(const std::string& id, SessionState state) {
    return WaitUntil(id, [state](const SessionInfo& i) { return i.state == state; });
  }

  std::atomic<int> build_threads_{0};
  std::atomic<int> polls_{0};
  std::unique_ptr<FrameStore> store_;
  std::unique_ptr<SessionManager> manager_;
};

TEST_F(SceneRecipeTest, RefusalWithinTheWaitIsCreatesAnswerAndLeavesNoSession) {
  Start();
  Scene scene;
  SessionInfo info;
  const Status s = Create(GatedRecipe(scene, nullptr, nullptr,
                                      Status(StatusCode::kResourceExhausted, "objects[0].sampling: too many")),
                          10s, &info);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(s.message(), "objects[0].sampling: too many");
  EXPECT_TRUE(manager_->List(kOwner).empty());
  EXPECT_TRUE(manager_->CheckQuota(kOwner).ok());
}

TEST_F(SceneRecipeTest, LateRefusalEndsTheSessionFailedWithItsMessage) {
  Start();
  Scene scene;
  Gate admit;
  SessionInfo info;
  ASSERT_TRUE(Create(GatedRecipe(scene, &admit, nullptr, InvalidArgumentError("objects[0]: outside")),
                     0ms, &info).ok());
  EXPECT_EQ(info.state, SessionState::kQueued);
  EXPECT_EQ(info.particle_count, 0);
  ASSERT_EQ(info.objects.size(), 2u);  // named by the plan before any particle exists
  EXPECT_EQ(info.progress.frames_total, 3);
  admit.open = true;
  info = WaitState(info.id, SessionState::kFailed);
  EXPECT_EQ(info.error, "objects[0]: outside");
  EXPECT_THAT(info.warnings, ElementsAre("objects[0].mesh: admitted with a note"));
}

TEST_F(SceneRecipeTest, BuildingIsWatchablePausableAndThenRuns) {
  SessionLimits limits;
  limits.threads = 1;  // not the machine's default, which the build must not keep
  Start(limits);
  Scene scene;
  Gate build;
  SessionInfo info;
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &build), 10s, &info).ok());
  info = WaitState(info.id, SessionState::kBuilding);
  EXPECT_EQ(info.particle_count, 0);
  for (int i = 0; i < 2000 && polls_ == 0; ++i) std::this_thread::sleep_for(1ms);  // build begun
  EXPECT_EQ(build_threads_, 1);

  ASSERT_TRUE(manager_->Pause(kOwner, info.id, &info).ok());
  EXPECT_EQ(info.state, SessionState::kPaused);
  std::this_thread::sleep_for(20ms);  // the poll in flight when paused returns, then none
  const int polls = polls_;
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(polls_, polls) << "the build went on while paused";
  ASSERT_TRUE(manager_->Resume(kOwner, info.id, &info).ok());
  WaitState(info.id, SessionState::kBuilding);
  for (int i = 0; i < 2000 && polls_ == polls; ++i) std::this_thread::sleep_for(1ms);
  EXPECT_GT(polls_, polls) << "the build did not go on after resume";

  build.open = true;
  info = WaitState(info.id, SessionState::kCompleted);
  EXPECT_EQ(info.particle_count, static_cast<std::int64_t>(scene.built.state.particles.size()));
  EXPECT_EQ(info.objects[0].particles + info.objects[1].particles, info.particle_count);
  EXPECT_EQ(info.progress.frames_done, 3);
  EXPECT_THAT(info.warnings, ElementsAre("objects[0].mesh: admitted with a note",
                                         "objects[1].mesh: sampled with a note"));
}

TEST_F(SceneRecipeTest, CancelAndDeleteWhileBuilding) {
  SessionLimits limits;
  limits.max_running = 2;
  Start(limits);
  Scene scene;
  Gate never;
  SessionInfo a, b;
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &never), 10s, &a).ok());
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &never), 10s, &b).ok());
  WaitState(a.id, SessionState::kBuilding);
  WaitState(b.id, SessionState::kBuilding);
  ASSERT_TRUE(manager_->Cancel(kOwner, a.id, &a).ok());
  EXPECT_EQ(a.state, SessionState::kCancelled);
  EXPECT_EQ(a.particle_count, 0);
  ASSERT_TRUE(manager_->Delete(kOwner, b.id).ok());
  EXPECT_EQ(manager_->List(kOwner).size(), 1u);
}

TEST_F(SceneRecipeTest, QueuedSessionsAreAdmittedWithoutARunSlot) {
  Start();  // one run slot
  Scene scene;
  Gate never;
  SessionInfo building, queued;
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &never), 10s, &building).ok());
  WaitState(building.id, SessionState::kBuilding);
  // Refused while the only slot is taken: the answer does not wait for the slot.
  const Status s = Create(GatedRecipe(scene, nullptr, nullptr, InvalidArgumentError("objects[0]: bad")),
                          10s, &queued);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, nullptr), 10s, &queued).ok());
  EXPECT_EQ(queued.state, SessionState::kQueued);
  ASSERT_TRUE(manager_->Cancel(kOwner, building.id, &building).ok());
  EXPECT_EQ(WaitState(queued.id, SessionState::kCompleted).progress.frames_done, 3);
}

TEST_F(SceneRecipeTest, StartPausedAdmitsButBuildsOnlyAfterResume) {
  Start();
  Scene scene;
  SessionInfo info;
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, nullptr), 10s, &info, /*paused=*/true).ok());
  EXPECT_EQ(info.state, SessionState::kPaused);
  std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(manager_->Get(kOwner, info.id, &info).ok());
  EXPECT_EQ(info.particle_count, 0);
  EXPECT_EQ(build_threads_, 0) << "built while paused";
  EXPECT_THAT(info.warnings, ElementsAre("objects[0].mesh: admitted with a note"));
  ASSERT_TRUE(manager_->Resume(kOwner, info.id, &info).ok());
  EXPECT_GT(WaitState(info.id, SessionState::kCompleted).particle_count, 0);
}

TEST_F(SceneRecipeTest, ShutdownCancelsSessionsWaitingOrBuilding) {
  Start();
  Scene scene;
  Gate never;
  SessionInfo building, waiting;
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &never), 10s, &building).ok());
  ASSERT_TRUE(Create(GatedRecipe(scene, nullptr, &never), 10s, &waiting).ok());
  WaitState(building.id, SessionState::kBuilding);
  manager_->Shutdown(ShutdownMode::kCancel, 0s);
  ASSERT_TRUE(manager_->Get(kOwner, building.id, &building).ok());
  ASSERT_TRUE(manager_->Get(kOwner, waiting.id, &waiting).ok());
  EXPECT_EQ(building.state, SessionState::kCancelled);
  EXPECT_EQ(waiting.state, SessionState::kCancelled);
}

}  // namespace
}  // namespace mpm
