// Session lifecycle through a real daemon on loopback: create -> RUNNING -> COMPLETED with its
// progress, times, objects and counts; WatchSession's events; pause / resume / start_paused;
// cancel and delete during a run; sessions queued behind --max-running 1.
#include <chrono>
#include <thread>
#include <utility>

#include <gmock/gmock.h>
#include <google/protobuf/util/time_util.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using google::protobuf::util::TimeUtil;
using test::Client;
using test::MakeScene;
using test::SceneSpec;

std::int64_t Nanos(const google::protobuf::Timestamp& t) { return TimeUtil::TimestampToNanoseconds(t); }

TEST(LifecycleTest, RunsToCompletionWithProgressTimesAndObjects) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec = test::TwoBoxes();
  spec.name = "two boxes";
  spec.attributes = {v1::Output::VELOCITY, v1::Output::MATERIAL};
  v1::Session created;
  const auto before = std::chrono::system_clock::now();
  ASSERT_TRUE(client.Create(MakeScene(spec), &created, false, {{"team", "a"}}).ok());
  EXPECT_THAT(created.id(), ::testing::StartsWith("s-"));
  // The scene builds in the session: any state up to RUNNING, depending on the machine's speed.
  EXPECT_TRUE(created.state() == v1::QUEUED || created.state() == v1::BUILDING ||
              created.state() == v1::RUNNING)
      << v1::SessionState_Name(created.state());
  EXPECT_EQ(created.owner(), "anonymous");
  EXPECT_EQ(created.scene_name(), "two boxes");
  EXPECT_EQ(created.labels().at("team"), "a");
  EXPECT_EQ(created.progress().frames_total(), 9);
  EXPECT_TRUE(created.has_create_time());
  EXPECT_FALSE(created.has_end_time());
  EXPECT_GE(Nanos(created.create_time()),
            std::chrono::duration_cast<std::chrono::nanoseconds>(before.time_since_epoch()).count());
  EXPECT_DOUBLE_EQ(created.frame_duration(), 1.0 / 120);
  EXPECT_DOUBLE_EQ(created.domain_extent().x(), 1.0);
  EXPECT_FALSE(created.meshing());
  ASSERT_EQ(created.attributes_size(), 2);
  EXPECT_EQ(created.attributes(0), v1::Output::VELOCITY);
  EXPECT_EQ(created.attributes(1), v1::Output::MATERIAL);
  ASSERT_EQ(created.objects_size(), 2);
  EXPECT_EQ(created.objects(0).name(), "water");
  EXPECT_EQ(created.objects(0).material(), "fluid");
  EXPECT_EQ(created.objects(0).material_model(), "fluid");
  EXPECT_EQ(created.objects(1).name(), "jelly");
  EXPECT_EQ(created.objects(1).material_model(), "elastic");

  const v1::Session done = client.WaitFinished(created.id());
  EXPECT_EQ(done.objects(0).particles() + done.objects(1).particles(), done.particle_count());
  // 0.25 m cube at 8 particles per (1/24 m) cell: 12^3 lattice points.
  EXPECT_EQ(done.objects(0).particles(), 12 * 12 * 12);
  EXPECT_EQ(done.state(), v1::COMPLETED);
  EXPECT_EQ(done.error(), "");
  EXPECT_EQ(done.progress().frames_done(), done.progress().frames_total());
  EXPECT_NEAR(done.progress().sim_time(),
              (done.progress().frames_total() - 1) * done.frame_duration(), 1e-12);
  EXPECT_GT(done.progress().substeps(), 8);
  EXPECT_EQ(done.progress().eta_seconds(), 0);
  ASSERT_TRUE(done.has_start_time());
  ASSERT_TRUE(done.has_end_time());
  EXPECT_LE(Nanos(done.create_time()), Nanos(done.start_time()));
  EXPECT_LE(Nanos(done.start_time()), Nanos(done.end_time()));
  EXPECT_EQ(done.oldest_frame(), 0);
  EXPECT_EQ(done.newest_frame(), 8);
  EXPECT_GT(done.particle_count(), 0);
}

TEST(LifecycleTest, WatchSessionSendsSnapshotProgressAndFinalState) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 5;
  const std::string id = client.MustCreate(MakeScene(spec), /*start_paused=*/true);
  grpc::ClientContext context;
  auto reader = client.Watch(id, &context);
  v1::SessionEvent event;
  ASSERT_TRUE(reader->Read(&event));
  EXPECT_EQ(event.kind(), v1::SessionEvent::SNAPSHOT);
  EXPECT_EQ(event.session().state(), v1::PAUSED);
  EXPECT_TRUE(event.has_time());
  const std::int64_t snapshot_frames = event.session().progress().frames_done();
  v1::Session s;
  ASSERT_TRUE(client.Resume(id, &s).ok());
  std::vector<v1::SessionEvent> events;
  while (reader->Read(&event)) events.push_back(event);
  const grpc::Status status = reader->Finish();
  EXPECT_TRUE(status.ok()) << test::Describe(status);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.back().kind(), v1::SessionEvent::STATE_CHANGED);
  EXPECT_EQ(events.back().session().state(), v1::COMPLETED);
  EXPECT_EQ(events.back().session().progress().frames_done(), 6);
  // The last frame has its PROGRESS too, just before COMPLETED.
  const v1::SessionEvent& last_frame = events[events.size() - 2];
  EXPECT_EQ(last_frame.kind(), v1::SessionEvent::PROGRESS);
  EXPECT_EQ(last_frame.session().progress().frames_done(), 6);
  // frames_done grows in PROGRESS events only, and every PROGRESS event says a new frame.
  std::int64_t frames = snapshot_frames;
  for (const v1::SessionEvent& e : events) {
    const std::int64_t done = e.session().progress().frames_done();
    if (e.kind() == v1::SessionEvent::PROGRESS) EXPECT_GT(done, frames);
    else EXPECT_EQ(done, frames) << v1::SessionEvent::Kind_Name(e.kind());
    frames = done;
  }
}

TEST(LifecycleTest, PauseStopsFramesAndResumeCompletes) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec = test::Endless();
  spec.frames = 25;
  const std::string id = client.MustCreate(MakeScene(spec));
  client.WaitForFrames(id, 2);
  v1::Session paused;
  ASSERT_TRUE(client.Pause(id, &paused).ok());
  EXPECT_EQ(paused.state(), v1::PAUSED);
  EXPECT_EQ(paused.progress().eta_seconds() >= 0, true);
  std::this_thread::sleep_for(300ms);
  const std::int64_t held = client.MustGet(id).progress().frames_done();
  EXPECT_LE(held, paused.progress().frames_done() + 1);  // at most the frame in flight
  std::this_thread::sleep_for(300ms);
  const v1::Session still = client.MustGet(id);
  EXPECT_EQ(still.state(), v1::PAUSED);
  EXPECT_EQ(still.progress().frames_done(), held);
  EXPECT_EQ(still.newest_frame(), held - 1);
  // Pausing again is allowed (no-op).
  ASSERT_TRUE(client.Pause(id, &paused).ok());
  v1::Session resumed;
  ASSERT_TRUE(client.Resume(id, &resumed).ok());
  EXPECT_EQ(resumed.state(), v1::RUNNING);
  const v1::Session done = client.WaitFinished(id);
  EXPECT_EQ(done.state(), v1::COMPLETED);
  EXPECT_EQ(done.progress().frames_done(), 26);
  EXPECT_NEAR(done.progress().sim_time(), 25.0 / 120, 1e-12);
}

TEST(LifecycleTest, StartPausedWaitsForResume) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  v1::Session created;
  SceneSpec spec;
  spec.frames = 3;
  ASSERT_TRUE(client.Create(MakeScene(spec), &created, /*start_paused=*/true).ok());
  EXPECT_EQ(created.state(), v1::PAUSED);
  std::this_thread::sleep_for(100ms);
  v1::Session s = client.MustGet(created.id());
  EXPECT_EQ(s.state(), v1::PAUSED);
  EXPECT_EQ(s.progress().frames_done(), 0);
  EXPECT_FALSE(s.has_start_time());
  EXPECT_EQ(s.oldest_frame(), -1);
  EXPECT_EQ(s.newest_frame(), -1);
  ASSERT_TRUE(client.Resume(created.id(), &s).ok());
  EXPECT_EQ(client.WaitFinished(created.id()).state(), v1::COMPLETED);
}

TEST(LifecycleTest, CancelDuringRunKeepsFramesReadable) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 3);
  v1::Session cancelled;
  ASSERT_TRUE(client.Cancel(id, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::CANCELLED);
  EXPECT_EQ(cancelled.error(), "cancelled by the client");
  EXPECT_TRUE(cancelled.has_end_time());
  const std::int64_t frames = cancelled.progress().frames_done();
  EXPECT_GE(frames, 3);
  EXPECT_EQ(cancelled.oldest_frame(), 0);
  EXPECT_EQ(cancelled.newest_frame(), frames - 1);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(client.MustGet(id).progress().frames_done(), frames);

  // Every frame produced is still there, and an open-ended stream ends normally after them.
  std::vector<test::ReceivedFrame> got;
  const grpc::Status st = client.Stream(test::StreamRequest(id), &got);
  EXPECT_TRUE(st.ok()) << test::Describe(st);
  EXPECT_EQ(got.size(), std::size_t(frames));
  // A stream that asks for a frame never produced ends OUT_OF_RANGE.
  const grpc::Status past = client.Stream(test::StreamRequest(id, 0, frames + 5), nullptr);
  EXPECT_EQ(past.error_code(), grpc::StatusCode::OUT_OF_RANGE) << test::Describe(past);
  EXPECT_THAT(past.error_message(), HasSubstr("CANCELLED"));
  v1::Session again;
  const grpc::Status twice = client.Cancel(id, &again);
  EXPECT_EQ(twice.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(twice.error_message(), HasSubstr("CANCELLED"));
}

TEST(LifecycleTest, DeleteDuringRunFreesFramesAndForgetsTheSession) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string keep = client.MustCreate(MakeScene(SceneSpec{}));
  client.WaitFinished(keep);
  const std::size_t kept_bytes = daemon->frame_store().bytes_used();
  EXPECT_GT(kept_bytes, 0u);
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 3);
  EXPECT_GT(daemon->frame_store().bytes_used(), kept_bytes);
  ASSERT_TRUE(client.Delete(id).ok());
  EXPECT_EQ(daemon->frame_store().bytes_used(), kept_bytes);
  v1::Session s;
  for (const grpc::Status& st : {client.Get(id, &s), client.Pause(id, &s), client.Resume(id, &s),
                                 client.Cancel(id, &s), client.Delete(id)}) {
    EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND) << test::Describe(st);
    EXPECT_THAT(st.error_message(), HasSubstr(id));
  }
  const grpc::Status stream = client.Stream(test::StreamRequest(id), nullptr);
  EXPECT_EQ(stream.error_code(), grpc::StatusCode::NOT_FOUND);
  v1::ListSessionsResponse list;
  ASSERT_TRUE(client.List({}, &list).ok());
  ASSERT_EQ(list.sessions_size(), 1);
  EXPECT_EQ(list.sessions(0).id(), keep);
  // The run slot is free again.
  const std::string next = client.MustCreate(MakeScene(SceneSpec{}));
  EXPECT_EQ(client.WaitFinished(next).state(), v1::COMPLETED);
}

TEST(LifecycleTest, DeleteEndsWatchAndStreamWithNotFound) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 1);
  grpc::Status watch_status, stream_status;
  std::thread watcher([&] {
    grpc::ClientContext c;
    client.Prepare(&c);
    v1::WatchSessionRequest r;
    r.set_session_id(id);
    auto reader = client.stub()->WatchSession(&c, r);
    v1::SessionEvent e;
    while (reader->Read(&e)) {
    }
    watch_status = reader->Finish();
  });
  std::thread streamer([&] { stream_status = client.Stream(test::StreamRequest(id), nullptr); });
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(client.Delete(id).ok());
  watcher.join();
  streamer.join();
  EXPECT_EQ(watch_status.error_code(), grpc::StatusCode::NOT_FOUND) << test::Describe(watch_status);
  EXPECT_EQ(stream_status.error_code(), grpc::StatusCode::NOT_FOUND) << test::Describe(stream_status);
}

TEST(LifecycleTest, SecondSessionWaitsQueuedBehindMaxRunningOne) {
  auto daemon = test::StartDaemon(test::TestOptions());  // --max-running 1
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 6;
  spec.fixed_dt = true;
  const std::string a = client.MustCreate(MakeScene(spec));
  v1::Session b, c;
  ASSERT_TRUE(client.Create(MakeScene(spec), &b).ok());
  ASSERT_TRUE(client.Create(MakeScene(spec), &c).ok());
  EXPECT_EQ(b.state(), v1::QUEUED);
  EXPECT_EQ(c.state(), v1::QUEUED);
  EXPECT_FALSE(b.has_start_time());
  // While a runs, b stays QUEUED with nothing produced.
  v1::Session sa = client.MustGet(a);
  while (sa.state() == v1::RUNNING || sa.state() == v1::QUEUED) {
    const v1::Session sb = client.MustGet(b.id());
    sa = client.MustGet(a);
    if (sa.state() != v1::RUNNING) break;
    EXPECT_EQ(sb.state(), v1::QUEUED);
    EXPECT_EQ(sb.progress().frames_done(), 0);
    std::this_thread::sleep_for(10ms);
  }
  sa = client.WaitFinished(a);
  const v1::Session fb = client.WaitFinished(b.id());
  const v1::Session fc = client.WaitFinished(c.id());
  for (const v1::Session* s : {&std::as_const(sa), &fb, &fc}) EXPECT_EQ(s->state(), v1::COMPLETED);
  EXPECT_GE(Nanos(fb.start_time()), Nanos(sa.end_time()));
  EXPECT_GE(Nanos(fc.start_time()), Nanos(fb.end_time()));
}

TEST(LifecycleTest, PausingTheRunningSessionLetsTheQueuedOneRun) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string a = client.MustCreate(MakeScene(test::Endless()));
  SceneSpec small;
  small.frames = 3;
  const std::string b = client.MustCreate(MakeScene(small));
  client.WaitForFrames(a, 1);
  v1::Session s;
  ASSERT_TRUE(client.Pause(a, &s).ok());
  EXPECT_EQ(client.WaitFinished(b).state(), v1::COMPLETED);
  ASSERT_TRUE(client.Resume(a, &s).ok());
  EXPECT_EQ(s.state(), v1::RUNNING);
  ASSERT_TRUE(client.Cancel(a, &s).ok());
  EXPECT_EQ(s.state(), v1::CANCELLED);
}

}  // namespace
}  // namespace mpm
