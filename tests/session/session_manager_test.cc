// SessionManager over a FrameStore, without gRPC: the lifecycle and its progress fields,
// frames equal to a direct engine run, queueing behind max_running, pause / resume /
// start_paused, cancel (also while meshing) and delete during a run, limits, ownership, waits
// and shutdown; ids that carry the node, other nodes' ids, recovery of old-style ids.
#include "session/session_manager.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base/log.h"
#include "scene/scene_builder.h"
#include "session/session_id.h"
#include "support/engine_reference.h"
#include "support/test_scenes.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using test::MakeScene;
using test::SceneSpec;

const std::string kOwner = "alice";

SceneSetup Build(const SceneSpec& spec) {
  SceneSetup setup;
  std::vector<std::string> warnings;
  const Status s = BuildScene(MakeScene(spec), SceneBuildOptions{}, &setup, &warnings);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return setup;
}

class SessionManagerTest : public ::testing::Test {
 protected:
  SessionManagerTest() { SetLogLevel(LogLevel::kError); }

  void Start(SessionLimits limits = {}, std::size_t budget = 64 << 20, DataDir* disk = nullptr,
             const std::string& node = "") {
    if (limits.threads == 0) limits.threads = 1;
    manager_.reset();
    store_ = std::make_unique<FrameStore>(budget, disk);
    manager_ = std::make_unique<SessionManager>(limits, store_.get(), disk, DurabilityOptions{}, node);
  }

  std::string Create(const SceneSpec& spec, bool paused = false, const std::string& owner = kOwner) {
    return CreateBuilt(spec.name, Build(spec), paused, owner);
  }
  // Creates a session of a scene built beforehand (no build time between creates).
  std::string CreateBuilt(const std::string& name, SceneSetup setup, bool paused = false,
                          const std::string& owner = kOwner) {
    SessionInfo info;
    const Status s = manager_->Create(owner, {{"k", "v"}}, name, std::move(setup), paused, &info);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return info.id;
  }

  SessionInfo Get(const std::string& id) {
    SessionInfo info;
    const Status s = manager_->Get(kOwner, id, &info);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return info;
  }

  // Waits (on the manager's change notifications) until `done`.
  SessionInfo WaitUntil(const std::string& id, const std::function<bool(const SessionInfo&)>& done,
                        std::chrono::seconds timeout = 120s) {  // the sanitizer trees are slow
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    SessionInfo info = Get(id);
    while (!done(info) && std::chrono::steady_clock::now() < deadline) {
      SessionInfo next;
      const Status s = manager_->WaitForChange(kOwner, id, info.version, deadline, &next);
      if (!s.ok()) break;
      info = next;
    }
    EXPECT_TRUE(done(info)) << "session " << id << " stayed " << SessionStateName(info.state)
                            << " with " << info.progress.frames_done << " frames";
    return info;
  }
  SessionInfo WaitFinished(const std::string& id) {
    return WaitUntil(id, [](const SessionInfo& i) { return IsFinished(i.state); });
  }

  std::unique_ptr<FrameStore> store_;
  std::unique_ptr<SessionManager> manager_;
};

TEST_F(SessionManagerTest, RunsToCompletionWithProgressAndEngineFrames) {
  Start();
  SceneSpec spec = test::TwoBoxes();
  spec.attributes = {v1::Output::VELOCITY, v1::Output::OBJECT};
  const auto before = Clock::now();
  const std::string id = Create(spec);
  const SessionInfo done = WaitFinished(id);
  EXPECT_EQ(done.state, SessionState::kCompleted);
  EXPECT_EQ(done.error, "");
  EXPECT_EQ(done.owner, kOwner);
  EXPECT_EQ(done.labels.at("k"), "v");
  EXPECT_EQ(done.progress.frames_total, 9);
  EXPECT_EQ(done.progress.frames_done, 9);
  EXPECT_DOUBLE_EQ(done.frame_duration, 1.0 / 120);
  EXPECT_NEAR(done.progress.sim_time, 8 * done.frame_duration, 1e-12);
  EXPECT_GT(done.progress.substeps, 8);
  EXPECT_EQ(done.progress.eta_seconds, 0);
  EXPECT_GE(done.start_time, before);
  EXPECT_GE(done.start_time, done.create_time);
  EXPECT_GE(done.end_time, done.start_time);
  EXPECT_EQ(done.oldest_frame, 0);
  EXPECT_EQ(done.newest_frame, 8);
  EXPECT_TRUE(done.velocity);
  EXPECT_TRUE(done.object);
  EXPECT_FALSE(done.material);
  ASSERT_EQ(done.objects.size(), 2u);
  EXPECT_EQ(done.objects[0].name, "water");
  EXPECT_EQ(done.objects[0].material, "fluid");
  EXPECT_EQ(done.objects[0].material_model, "fluid");
  EXPECT_EQ(done.objects[1].material_model, "elastic");
  EXPECT_EQ(done.objects[0].particles + done.objects[1].particles, done.particle_count);
  EXPECT_GT(done.objects[1].particles, 0);

  const auto reference = test::EnginePositions(MakeScene(spec), 8);
  ASSERT_EQ(reference.size(), 9u);
  std::int64_t substeps = 0;
  for (int k = 0; k <= 8; ++k) {
    std::shared_ptr<const Frame> f;
    ASSERT_TRUE(manager_->GetFrame(kOwner, id, k, &f).ok());
    EXPECT_EQ(f->index, k);
    EXPECT_NEAR(f->time, k / 120.0, 1e-12);
    EXPECT_GE(f->substeps, substeps);
    substeps = f->substeps;
    EXPECT_EQ(f->positions, reference[k]) << "frame " << k;  // bit for bit
    EXPECT_EQ(f->velocities.size(), f->positions.size());
    EXPECT_EQ(f->object.size(), std::size_t(done.particle_count));
    EXPECT_TRUE(f->material.empty());
  }
  EXPECT_EQ(substeps, done.progress.substeps);
  std::shared_ptr<const Frame> f;
  EXPECT_EQ(manager_->GetFrame(kOwner, id, 9, &f).code(), StatusCode::kOutOfRange);
}

TEST_F(SessionManagerTest, QueuesBehindMaxRunningAndStartsInOrder) {
  SessionLimits limits;
  limits.max_running = 1;
  Start(limits);
  SceneSpec spec;
  spec.frames = 4;
  spec.fixed_dt = true;  // slow enough that the others are seen queued
  // Built before the first create, so that b and c are queued while a has barely started
  // (building them after a had started let a finish first on a loaded machine).
  SceneSetup setups[3] = {Build(spec), Build(spec), Build(spec)};
  const std::string a = CreateBuilt(spec.name, std::move(setups[0]));
  const std::string b = CreateBuilt(spec.name, std::move(setups[1]));
  const std::string c = CreateBuilt(spec.name, std::move(setups[2]));
  EXPECT_EQ(Get(a).state, SessionState::kRunning);
  EXPECT_EQ(Get(b).state, SessionState::kQueued);
  EXPECT_EQ(Get(c).state, SessionState::kQueued);
  EXPECT_EQ(Get(b).start_time, Clock::time_point{});
  const SessionInfo ia = WaitFinished(a), ib = WaitFinished(b), ic = WaitFinished(c);
  for (const SessionInfo* i : {&ia, &ib, &ic}) EXPECT_EQ(i->state, SessionState::kCompleted);
  EXPECT_GE(ib.start_time, ia.end_time);
  EXPECT_GE(ic.start_time, ib.end_time);
}

TEST_F(SessionManagerTest, PauseHoldsFramesAndResumeCompletes) {
  Start();
  SceneSpec spec = test::Endless();
  spec.frames = 30;
  const std::string id = Create(spec);
  WaitUntil(id, [](const SessionInfo& i) { return i.progress.frames_done >= 2; });
  SessionInfo paused;
  ASSERT_TRUE(manager_->Pause(kOwner, id, &paused).ok());
  EXPECT_EQ(paused.state, SessionState::kPaused);
  std::this_thread::sleep_for(300ms);  // a frame in flight may still land
  const std::int64_t held = Get(id).progress.frames_done;
  EXPECT_LE(held, paused.progress.frames_done + 1);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(Get(id).progress.frames_done, held);
  EXPECT_EQ(Get(id).state, SessionState::kPaused);
  SessionInfo resumed;
  ASSERT_TRUE(manager_->Resume(kOwner, id, &resumed).ok());
  EXPECT_EQ(resumed.state, SessionState::kRunning);
  const SessionInfo done = WaitFinished(id);
  EXPECT_EQ(done.state, SessionState::kCompleted);
  EXPECT_EQ(done.progress.frames_done, 31);
  SessionInfo info;
  const Status again = manager_->Pause(kOwner, id, &info);
  EXPECT_EQ(again.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(again.message(), HasSubstr("COMPLETED"));
  EXPECT_EQ(manager_->Cancel(kOwner, id, &info).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(manager_->Resume(kOwner, id, &info).code(), StatusCode::kFailedPrecondition);
}

TEST_F(SessionManagerTest, StartPausedWaitsForResume) {
  Start();
  SceneSpec spec;
  spec.frames = 3;
  const std::string id = Create(spec, /*paused=*/true);
  std::this_thread::sleep_for(100ms);
  SessionInfo info = Get(id);
  EXPECT_EQ(info.state, SessionState::kPaused);
  EXPECT_EQ(info.progress.frames_done, 0);
  EXPECT_EQ(info.start_time, Clock::time_point{});
  ASSERT_TRUE(manager_->Resume(kOwner, id, &info).ok());
  EXPECT_EQ(WaitFinished(id).state, SessionState::kCompleted);
}

TEST_F(SessionManagerTest, CancelKeepsFramesReadable) {
  Start();
  const std::string id = Create(test::Endless());
  WaitUntil(id, [](const SessionInfo& i) { return i.progress.frames_done >= 2; });
  SessionInfo info;
  ASSERT_TRUE(manager_->Cancel(kOwner, id, &info).ok());
  EXPECT_EQ(info.state, SessionState::kCancelled);  // Cancel returns once the worker stopped
  EXPECT_EQ(info.error, "cancelled by the client");
  EXPECT_NE(info.end_time, Clock::time_point{});
  const std::int64_t frames = info.progress.frames_done;
  EXPECT_GE(frames, 2);
  EXPECT_EQ(info.newest_frame, frames - 1);
  for (std::int64_t k = 0; k < frames; ++k) {
    std::shared_ptr<const Frame> f;
    EXPECT_TRUE(manager_->GetFrame(kOwner, id, k, &f).ok()) << k;
  }
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(Get(id).progress.frames_done, frames);
  bool ready = true;
  const Status never = manager_->WaitForFrame(kOwner, id, frames, std::chrono::steady_clock::now() + 1s, &ready);
  EXPECT_EQ(never.code(), StatusCode::kOutOfRange);
  EXPECT_THAT(never.message(), HasSubstr("CANCELLED"));
}

TEST_F(SessionManagerTest, CancelWhileMeshingAFrameEndsCancelledWithoutIt) {
  Start();
  // Frame 0's meshing (a fine mesh, 100 smoothing iterations) takes far longer than the wait
  // below: the cancel lands inside it (or before it), never after, and the mesher stops there.
  SceneSpec spec;
  spec.frames = 1;
  spec.resolution = 32;
  spec.boxes = {test::BoxSpec{"box", "fluid", 0.5, 0.5, 0.5, 0.5}};
  spec.meshing = true;
  spec.mesh_resolution = 256;
  v1::Scene scene = MakeScene(spec);
  scene.mutable_output()->set_mesh_smoothing(100);
  SceneSetup setup;
  std::vector<std::string> warnings;
  ASSERT_TRUE(BuildScene(scene, SceneBuildOptions{}, &setup, &warnings).ok());
  SessionInfo info;
  ASSERT_TRUE(manager_->Create(kOwner, {}, "mesh", std::move(setup), false, &info).ok());
  std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(manager_->Cancel(kOwner, info.id, &info).ok());
  EXPECT_EQ(info.state, SessionState::kCancelled);
  EXPECT_EQ(info.error, "cancelled by the client");
  EXPECT_EQ(info.progress.frames_done, 0);  // frame 0 was never finished
  std::shared_ptr<const Frame> f;
  EXPECT_EQ(manager_->GetFrame(kOwner, info.id, 0, &f).code(), StatusCode::kOutOfRange);
}

TEST_F(SessionManagerTest, CancelQueuedAndDeleteRunning) {
  Start();
  const std::string running = Create(test::Endless());
  const std::string queued = Create(test::Endless());
  WaitUntil(running, [](const SessionInfo& i) { return i.progress.frames_done >= 1; });
  SessionInfo info;
  ASSERT_TRUE(manager_->Cancel(kOwner, queued, &info).ok());
  EXPECT_EQ(info.state, SessionState::kCancelled);
  EXPECT_EQ(info.progress.frames_done, 0);
  EXPECT_GT(store_->bytes_used(), 0u);

  // A reader waiting for a frame of the session being deleted learns it is gone.
  Status waited;
  std::thread waiter([&] {
    bool ready = false;
    waited = manager_->WaitForFrame(kOwner, running, 99999, std::chrono::steady_clock::now() + 10s, &ready);
  });
  std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(manager_->Delete(kOwner, running).ok());
  waiter.join();
  EXPECT_EQ(waited.code(), StatusCode::kNotFound);
  EXPECT_EQ(store_->bytes_used(), 0u);
  EXPECT_EQ(manager_->Get(kOwner, running, &info).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->Delete(kOwner, running).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->List(kOwner).size(), 1u);
}

TEST_F(SessionManagerTest, LimitsAndOwnership) {
  SessionLimits limits;
  limits.max_sessions = 3;
  limits.max_sessions_per_client = 2;
  Start(limits);
  SceneSpec spec;
  Create(spec, true);
  Create(spec, true);
  SessionInfo info;
  Status s = manager_->Create(kOwner, {}, "", Build(spec), true, &info);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("--max-sessions-per-client 2"));
  const std::string bobs = Create(spec, true, "bob");
  s = manager_->Create("carol", {}, "", Build(spec), true, &info);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("--max-sessions 3"));
  EXPECT_EQ(manager_->CheckQuota("carol").code(), StatusCode::kResourceExhausted);

  // Another client's session does not exist for alice.
  EXPECT_EQ(manager_->Get(kOwner, bobs, &info).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->Pause(kOwner, bobs, &info).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->Cancel(kOwner, bobs, &info).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->Delete(kOwner, bobs).code(), StatusCode::kNotFound);
  EXPECT_EQ(manager_->List(kOwner).size(), 2u);
  EXPECT_EQ(manager_->List("bob").size(), 1u);
  ASSERT_TRUE(manager_->Delete("bob", bobs).ok());
  EXPECT_TRUE(manager_->CheckQuota("carol").ok());
}

TEST_F(SessionManagerTest, FrameLargerThanTheFrameMemoryIsRefused) {
  Start({}, 1000);
  SessionInfo info;
  const Status s = manager_->Create(kOwner, {}, "", Build(SceneSpec{}), false, &info);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("--frame-memory"));
}

// A session holding more than max_session_memory ends FAILED, keeping the frames it made.
TEST_F(SessionManagerTest, SessionOverItsMemoryFailsKeepingItsFrames) {
  SessionLimits limits;
  limits.max_session_memory = 1;  // frame 0 is handed over, then the run ends
  Start(limits);
  const std::string id = Create(SceneSpec{});
  const SessionInfo info = WaitFinished(id);
  EXPECT_EQ(info.state, SessionState::kFailed);
  EXPECT_THAT(info.error, HasSubstr("frame 1: memory: the run holds "));
  EXPECT_THAT(info.error, HasSubstr("above the limit 1"));
  EXPECT_EQ(info.progress.frames_done, 1);
  std::shared_ptr<const Frame> frame;
  EXPECT_TRUE(manager_->GetFrame(kOwner, id, 0, &frame).ok());
}

TEST_F(SessionManagerTest, ShutdownCancelsRunningAndQueuedSessions) {
  Start();
  const std::string running = Create(test::Endless());
  const std::string queued = Create(test::Endless());
  WaitUntil(running, [](const SessionInfo& i) { return i.progress.frames_done >= 1; });
  manager_->Shutdown(ShutdownMode::kCancel, 0s);
  for (const std::string& id : {running, queued}) {
    const SessionInfo info = Get(id);
    EXPECT_EQ(info.state, SessionState::kCancelled);
    EXPECT_EQ(info.error, "daemon shutting down");
  }
  SessionInfo info;
  EXPECT_EQ(manager_->Create(kOwner, {}, "", Build(SceneSpec{}), false, &info).code(),
            StatusCode::kUnavailable);
}

TEST_F(SessionManagerTest, ShutdownFinishLetsSessionsComplete) {
  Start();
  SceneSpec spec;
  spec.frames = 6;
  const std::string a = Create(spec), b = Create(spec);
  manager_->Shutdown(ShutdownMode::kFinish, 20s);
  EXPECT_EQ(Get(a).state, SessionState::kCompleted);
  EXPECT_EQ(Get(b).state, SessionState::kCompleted);
}

TEST_F(SessionManagerTest, IdsCarryTheNodeAndOtherNodesIdsAreUnavailable) {
  Start({}, 64 << 20, nullptr, "n1");
  const std::string id = Create(SceneSpec{}, /*paused=*/true);
  EXPECT_EQ(SessionIdNode(id), "n1");
  EXPECT_EQ(Get(id).id, id);

  // Another node's id: its owner is elsewhere (down, or the front sent the call here).
  const std::string foreign = "s-n2-0123456789ab";
  const std::string message = ForeignSessionMessage(foreign, "n2");
  SessionInfo info;
  std::shared_ptr<const Frame> frame;
  bool ready = false;
  const auto soon = std::chrono::steady_clock::now() + 10ms;
  for (const Status& s : {manager_->Get(kOwner, foreign, &info), manager_->Pause(kOwner, foreign, &info),
                          manager_->Resume(kOwner, foreign, &info), manager_->Cancel(kOwner, foreign, &info),
                          manager_->Delete(kOwner, foreign), manager_->GetFrame(kOwner, foreign, 0, &frame),
                          manager_->WaitForChange(kOwner, foreign, 0, soon, &info),
                          manager_->WaitForFrame(kOwner, foreign, 0, soon, &ready)}) {
    EXPECT_EQ(s.code(), StatusCode::kUnavailable) << s.ToString();
    EXPECT_EQ(s.message(), message);
  }
  // This node's unknown ids, ids without a node, and other clients' sessions: NOT_FOUND.
  for (const std::string& unknown : {std::string("s-n1-0123456789ab"), std::string("s-0123456789ab"),
                                     std::string("s-none")})
    EXPECT_EQ(manager_->Get(kOwner, unknown, &info).code(), StatusCode::kNotFound) << unknown;
  EXPECT_EQ(manager_->Get("bob", id, &info).code(), StatusCode::kNotFound);
}

TEST_F(SessionManagerTest, RecoversOldStyleAndOtherNodesIdsItHolds) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("mpm_manager_nodes_" + std::to_string(getpid()));
  std::filesystem::remove_all(root);
  DataDir disk;
  ASSERT_TRUE(disk.Open(root).ok());
  // A data dir of daemons before nodes ("s-<hex>"), and a session whose id names another node
  // (the dir was moved, or --node-id changed): both held here, so both served here.
  for (const char* id : {"s-0123456789ab", "s-old-00000000000a"}) {
    SessionInfo info;
    info.id = id;
    info.owner = kOwner;
    info.state = SessionState::kCompleted;
    info.create_time = Clock::now();
    info.sequence = id[2] == '0' ? 1 : 2;
    ASSERT_TRUE(disk.WriteInfo(info).ok());
  }
  Start({}, 64 << 20, &disk, "n1");
  manager_->Recover([](const std::string&, SceneSetup*) { return Status::Ok(); });
  EXPECT_EQ(Get("s-0123456789ab").state, SessionState::kCompleted);
  EXPECT_EQ(Get("s-old-00000000000a").state, SessionState::kCompleted);
  EXPECT_EQ(manager_->List(kOwner).size(), 2u);
  const std::string fresh = Create(SceneSpec{}, /*paused=*/true);
  EXPECT_EQ(SessionIdNode(fresh), "n1");
  EXPECT_EQ(manager_->List(kOwner).front().id, fresh);  // newest first, after the recovered ones
  ASSERT_TRUE(manager_->Delete(kOwner, "s-0123456789ab").ok());
  EXPECT_FALSE(std::filesystem::exists(root / "sessions" / "s-0123456789ab"));
  manager_.reset();
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace mpm
