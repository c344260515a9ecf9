// Scenes built in the session, off the RPC thread, through a real daemon on loopback:
// CreateSession answers before any particle is sampled; BUILDING is watchable, pausable,
// cancellable and deletable; a refusal found after --admission-wait-ms ends the session
// FAILED with the message CreateSession would have answered. (A small scene's BUILDING ->
// RUNNING -> COMPLETED is lifecycle_test's.)
#include <chrono>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"

namespace mpm {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using test::Client;
using test::MakeScene;
using test::SceneSpec;

// One box 0.9 m wide at 128 cells and 8 particles per cell: about 12 million particles,
// admitted by the default limits, seconds of sampling on one thread.
v1::Scene HeavyScene() {
  SceneSpec spec;
  spec.resolution = 128;
  spec.boxes[0].size = 0.9;
  spec.boxes[0].y = 0.5;
  return MakeScene(spec);
}

TEST(BuildingTest, CreateSessionAnswersBeforeSamplingAndBuildingCancels) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  v1::Session s;
  const grpc::Status created = client.Create(HeavyScene(), &s);
  ASSERT_TRUE(created.ok()) << test::Describe(created);
  EXPECT_THAT(s.state(), AnyOf(v1::QUEUED, v1::BUILDING));
  EXPECT_EQ(s.particle_count(), 0);
  EXPECT_EQ(s.progress().frames_total(), 9);  // from the plan: known before the particles
  ASSERT_EQ(s.objects_size(), 1);
  EXPECT_EQ(s.objects(0).name(), "box");
  s = client.WaitForState(s.id(), v1::BUILDING);
  ASSERT_EQ(s.state(), v1::BUILDING);
  ASSERT_TRUE(client.Cancel(s.id(), &s).ok());
  EXPECT_EQ(s.state(), v1::CANCELLED);
  EXPECT_EQ(s.particle_count(), 0);
  EXPECT_EQ(s.oldest_frame(), -1);
}

TEST(BuildingTest, BuildingPausesResumesAndDeletes) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(HeavyScene());
  ASSERT_EQ(client.WaitForState(id, v1::BUILDING).state(), v1::BUILDING);
  v1::Session s;
  ASSERT_TRUE(client.Pause(id, &s).ok());
  EXPECT_EQ(s.state(), v1::PAUSED);
  // A paused build takes no run slot: a small scene runs to the end meanwhile.
  SceneSpec small;
  small.frames = 2;
  const std::string other = client.MustCreate(MakeScene(small));
  EXPECT_EQ(client.WaitFinished(other).state(), v1::COMPLETED);
  EXPECT_EQ(client.MustGet(id).state(), v1::PAUSED);
  ASSERT_TRUE(client.Resume(id, &s).ok());
  EXPECT_THAT(s.state(), AnyOf(v1::QUEUED, v1::BUILDING));
  ASSERT_TRUE(client.Delete(id).ok());
  EXPECT_EQ(client.Get(id, &s).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(BuildingTest, WatchSeesBuilding) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(HeavyScene(), /*start_paused=*/true);
  grpc::ClientContext context;
  auto reader = client.Watch(id, &context);
  v1::SessionEvent event;
  ASSERT_TRUE(reader->Read(&event));
  EXPECT_EQ(event.session().state(), v1::PAUSED);
  v1::Session s;
  ASSERT_TRUE(client.Resume(id, &s).ok());
  bool building = false;
  while (!building && reader->Read(&event))
    building = event.kind() == v1::SessionEvent::STATE_CHANGED && event.session().state() == v1::BUILDING;
  ASSERT_TRUE(building);
  EXPECT_EQ(event.session().particle_count(), 0);
  ASSERT_TRUE(client.Cancel(id, &s).ok());
  while (reader->Read(&event)) {
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(event.session().state(), v1::CANCELLED);
}

TEST(BuildingTest, RefusalAfterTheAdmissionWaitEndsTheSessionFailed) {
  DaemonOptions options = test::TestOptions();
  options.service.admission_wait = 0ms;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.boxes[0].x = 3;  // outside the 1 m domain
  v1::Session s;
  const grpc::Status created = client.Create(MakeScene(spec), &s);
  ASSERT_TRUE(created.ok()) << test::Describe(created);
  s = client.WaitFinished(s.id());
  EXPECT_EQ(s.state(), v1::FAILED);
  EXPECT_THAT(s.error(), HasSubstr("objects[0]: its transformed bounding box"));
  EXPECT_EQ(s.particle_count(), 0);
}

}  // namespace
}  // namespace mpm
