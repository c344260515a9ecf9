// Every limit and error code of mpm.v1.Simulation with its message, through a real daemon:
// sessions in total and per client, scene limits (particles, resolution, frames), request bytes,
// validation reporting every problem, unknown ids, finished sessions, frames too big for one
// message, mesh paths, bad requests, and ListSessions filters and pagination.
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"
#include "scene/scene_builder.h"
#include "scene/scene_json.h"
#include "support/hostile_scenes.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;
using test::Client;
using test::MakeScene;
using test::SceneSpec;
namespace fs = std::filesystem;

// A temporary folder removed at the end of the test.
struct TempDir {
  TempDir() {
    path = fs::temp_directory_path() /
           ("mpm_errors_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
  fs::path path;
  static inline int counter = 0;
};

// A closed cube of edge 1 centred on the origin, as OBJ text.
std::string CubeObj() {
  return "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
         "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
         "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
         "f 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n";
}

// The default scene with its object replaced by a 0.2 m mesh cube.
v1::Scene MeshScene(const std::string& path, const std::string& data = "") {
  v1::Scene scene = MakeScene(SceneSpec{});
  v1::Object* o = scene.mutable_objects(0);
  if (!path.empty()) o->mutable_mesh()->set_path(path);
  if (!data.empty()) {
    o->mutable_mesh()->set_data(data);
    o->mutable_mesh()->set_format("obj");
  }
  o->mutable_transform()->set_scale(0.2);
  return scene;
}

TEST(ErrorsTest, SessionsInTotalAndPerClient) {
  TempDir dir;
  DaemonOptions options = test::TestOptions();
  options.auth_tokens = dir.Write("tokens", "alice-token-0123456789 alice\nbob-token-0123456789 bob\n");
  options.sessions.max_sessions = 3;
  options.sessions.max_sessions_per_client = 2;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client alice(daemon->port(), "alice-token-0123456789"), bob(daemon->port(), "bob-token-0123456789");
  const v1::Scene scene = MakeScene(SceneSpec{});
  v1::Session s;
  const std::string a1 = alice.MustCreate(scene, true);
  alice.MustCreate(scene, true);
  EXPECT_CODE(alice.Create(scene, &s, true), RESOURCE_EXHAUSTED,
              "client \"alice\" holds 2 sessions, its limit (--max-sessions-per-client 2)");
  bob.MustCreate(scene, true);
  EXPECT_CODE(bob.Create(scene, &s, true), RESOURCE_EXHAUSTED,
              "the daemon holds 3 sessions, its limit (--max-sessions 3)");
  // Finished sessions count until deleted.
  ASSERT_TRUE(alice.Cancel(a1, &s).ok());
  EXPECT_CODE(bob.Create(scene, &s, true), RESOURCE_EXHAUSTED, "--max-sessions 3");
  ASSERT_TRUE(alice.Delete(a1).ok());
  EXPECT_TRUE(bob.Create(scene, &s, true).ok());
}

TEST(ErrorsTest, SceneLimitsNameTheField) {
  DaemonOptions options = test::TestOptions();
  options.service.scene.max_particles = 1000;
  options.service.scene.max_resolution = 20;
  options.service.scene.max_frames = 5;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  v1::Session s;
  SceneSpec spec;
  spec.resolution = 16;
  spec.frames = 5;
  // 0.25 m at 16 cells, 8 per cell: 8^3 = 512 particles fit; two such boxes do not.
  EXPECT_TRUE(client.Create(MakeScene(spec), &s, true).ok());
  spec.boxes.push_back(test::BoxSpec{"second", "fluid", 0.25, 0.5, 0.7, 0.5});
  // Admission refuses it before sampling: 512 + 512 particles (estimate, exact for boxes on
  // the lattice) above 1000.
  EXPECT_CODE(client.Create(MakeScene(spec), &s), RESOURCE_EXHAUSTED,
              "objects[1].sampling: about 1024 particles (estimate) above the limit 1000");
  spec = SceneSpec{};  // 24 cells, 8 frames
  const grpc::Status both = client.Create(MakeScene(spec), &s);
  EXPECT_CODE(both, RESOURCE_EXHAUSTED, "domain.resolution: 24 is above the limit 20");
  EXPECT_THAT(both.error_message(), HasSubstr("time.frames: 8 is above the limit 5"));
  // An over-limit value and an invalid one: INVALID_ARGUMENT naming both.
  v1::Scene scene = MakeScene(spec);
  scene.mutable_objects(0)->set_material("snowy");
  const grpc::Status mixed = client.Create(scene, &s);
  EXPECT_CODE(mixed, INVALID_ARGUMENT, "objects[0].material: unknown material \"snowy\"");
  EXPECT_THAT(mixed.error_message(), HasSubstr("domain.resolution: 24 is above the limit 20"));
}

TEST(ErrorsTest, BadSceneListsEveryProblem) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  v1::Scene scene = MakeScene(test::TwoBoxes());
  scene.mutable_objects(0)->set_material("snowy");
  scene.mutable_domain()->mutable_walls()->set_friction(-1);
  scene.mutable_objects(1)->mutable_box()->mutable_size()->set_y(0);
  v1::Session s;
  const grpc::Status st = client.Create(scene, &s);
  EXPECT_CODE(st, INVALID_ARGUMENT, "objects[0].material: unknown material \"snowy\"");
  EXPECT_THAT(st.error_message(), HasSubstr("domain.walls.friction: -1 is outside [0, 10]"));
  EXPECT_THAT(st.error_message(), HasSubstr("objects[1].box.size.y: 0 must be > 0"));
  EXPECT_CODE(client.Create(v1::Scene(), &s), INVALID_ARGUMENT, "objects");
  v1::CreateSessionRequest empty;
  grpc::ClientContext c;
  client.Prepare(&c);
  EXPECT_CODE(client.stub()->CreateSession(&c, empty, &s), INVALID_ARGUMENT, "scene: required");
  // Particles outside the domain are found when building.
  scene = MakeScene(SceneSpec{});
  scene.mutable_objects(0)->mutable_transform()->mutable_translation()->set_x(0.95);
  EXPECT_CODE(client.Create(scene, &s), INVALID_ARGUMENT, "objects[0]: ");
  // Labels.
  EXPECT_CODE(client.Create(MakeScene(SceneSpec{}), &s, false, {{std::string(64, 'k'), "v"}}),
              INVALID_ARGUMENT, "labels: key");
  EXPECT_CODE(client.Create(MakeScene(SceneSpec{}), &s, false, {{"k", std::string(256, 'v')}}),
              INVALID_ARGUMENT, "labels[\"k\"]");
  v1::ListSessionsResponse list;
  ASSERT_TRUE(client.List({}, &list).ok());
  EXPECT_EQ(list.sessions_size(), 0);  // nothing was created
}

TEST(ErrorsTest, SceneBytesOverTheLimit) {
  DaemonOptions options = test::TestOptions();
  options.service.max_scene_bytes = 64 << 10;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  std::string big = CubeObj();
  while (big.size() < (100 << 10)) big += "# padding comment line to make the file larger\n";
  v1::Session s;
  EXPECT_CODE(client.Create(MeshScene("", big), &s), RESOURCE_EXHAUSTED, "(--max-scene-bytes)");
  EXPECT_TRUE(client.Create(MeshScene("", CubeObj()), &s).ok());
  // Beyond what the server reads at all (max-scene-bytes + 1 MiB, at least 4 MiB): gRPC's own
  // RESOURCE_EXHAUSTED.
  while (big.size() < (5 << 20)) big += big;
  EXPECT_EQ(client.Create(MeshScene("", big), &s).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(client.Create(MeshScene("", CubeObj()), &s).ok());  // the channel still works
}

TEST(ErrorsTest, UnknownSessionIsNotFoundEverywhere) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = "s-000000000000";
  v1::Session s;
  EXPECT_CODE(client.Get(id, &s), NOT_FOUND, "session \"s-000000000000\" not found");
  EXPECT_CODE(client.Pause(id, &s), NOT_FOUND, id);
  EXPECT_CODE(client.Resume(id, &s), NOT_FOUND, id);
  EXPECT_CODE(client.Cancel(id, &s), NOT_FOUND, id);
  EXPECT_CODE(client.Delete(id), NOT_FOUND, id);
  EXPECT_CODE(client.Stream(test::StreamRequest(id), nullptr), NOT_FOUND, id);
  v1::GetFrameRequest r;
  r.set_session_id(id);
  v1::GetFrameResponse f;
  EXPECT_CODE(client.GetFrame(r, &f), NOT_FOUND, id);
  grpc::ClientContext c;
  client.Prepare(&c);
  v1::WatchSessionRequest w;
  w.set_session_id(id);
  auto reader = client.stub()->WatchSession(&c, w);
  v1::SessionEvent e;
  EXPECT_FALSE(reader->Read(&e));
  EXPECT_CODE(reader->Finish(), NOT_FOUND, id);
  EXPECT_CODE(client.Get("", &s), NOT_FOUND, "not found");
}

TEST(ErrorsTest, FinishedSessionsRefuseStateChanges) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 2;
  const std::string id = client.MustCreate(MakeScene(spec));
  ASSERT_EQ(client.WaitFinished(id).state(), v1::COMPLETED);
  v1::Session s;
  EXPECT_CODE(client.Pause(id, &s), FAILED_PRECONDITION, "is COMPLETED");
  EXPECT_CODE(client.Resume(id, &s), FAILED_PRECONDITION, "is COMPLETED");
  EXPECT_CODE(client.Cancel(id, &s), FAILED_PRECONDITION, "is COMPLETED");
  // Resuming what is not paused is a no-op.
  const std::string paused = client.MustCreate(MakeScene(test::Endless()), true);
  ASSERT_TRUE(client.Resume(paused, &s).ok());
  ASSERT_TRUE(client.Resume(paused, &s).ok());
  EXPECT_THAT(s.state(), ::testing::AnyOf(v1::BUILDING, v1::RUNNING));  // in its run slot
  ASSERT_TRUE(client.Cancel(paused, &s).ok());
  // Deleting a finished session is fine.
  EXPECT_TRUE(client.Delete(id).ok());
}

TEST(ErrorsTest, GetFrameTooBigForOneMessage) {
  DaemonOptions options = test::TestOptions();
  options.service.max_message_bytes = 128 << 10;  // 64 KiB of it reserved for the header
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 1;
  spec.boxes[0].size = 0.4;  // 19^3 particles: 82 KB of positions
  const std::string id = client.MustCreate(MakeScene(spec));
  ASSERT_EQ(client.WaitFinished(id).state(), v1::COMPLETED);
  v1::GetFrameRequest r;
  r.set_session_id(id);
  r.set_frame(1);
  v1::GetFrameResponse f;
  EXPECT_CODE(client.GetFrame(r, &f), RESOURCE_EXHAUSTED,
              "too large for one message (--max-message-bytes 131072); use StreamFrames");
  // Quantised positions fit; StreamFrames always works.
  r.mutable_content()->set_particles(true);
  r.mutable_content()->set_position_encoding(v1::UINT16);
  EXPECT_TRUE(client.GetFrame(r, &f).ok());
  std::vector<test::ReceivedFrame> frames;
  EXPECT_TRUE(client.Stream(test::StreamRequest(id), &frames).ok());
  EXPECT_EQ(frames.size(), 2u);
}

TEST(ErrorsTest, MeshPaths) {
  TempDir dir;
  dir.Write("cube.obj", CubeObj());
  v1::Session s;
  {
    auto daemon = test::StartDaemon(test::TestOptions());  // no --mesh-path
    ASSERT_TRUE(daemon);
    Client client(daemon->port());
    EXPECT_CODE(client.Create(MeshScene("cube.obj"), &s), INVALID_ARGUMENT,
                "objects[0].mesh.path: this daemon reads no mesh files");
    EXPECT_CODE(client.Create(MeshScene((dir.path / "cube.obj").string()), &s), INVALID_ARGUMENT,
                "objects[0].mesh.path");
    // Embedded meshes need no folder.
    ASSERT_TRUE(client.Create(MeshScene("", CubeObj()), &s).ok());
    EXPECT_EQ(client.WaitBuilt(s.id()).objects(0).particles(), 10 * 10 * 10);
  }
  DaemonOptions options = test::TestOptions();
  options.service.mesh_path = {dir.path.string()};
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  EXPECT_CODE(client.Create(MeshScene((dir.path / "cube.obj").string()), &s), INVALID_ARGUMENT,
              "is absolute; the daemon only reads paths relative to its --mesh-path folders");
  EXPECT_CODE(client.Create(MeshScene("../cube.obj"), &s), INVALID_ARGUMENT, "leaves the mesh folders");
  EXPECT_CODE(client.Create(MeshScene("sub/../../cube.obj"), &s), INVALID_ARGUMENT, "(..)");
  // A missing file is a bad scene, not an unknown session.
  EXPECT_CODE(client.Create(MeshScene("nothere.obj"), &s), INVALID_ARGUMENT,
              "objects[0].mesh.path: \"nothere.obj\" not found");
  ASSERT_TRUE(client.Create(MeshScene("cube.obj"), &s).ok());
  EXPECT_EQ(client.WaitBuilt(s.id()).objects(0).particles(), 10 * 10 * 10);
  EXPECT_EQ(client.WaitFinished(s.id()).state(), v1::COMPLETED);
}

// An open mesh (the cube without its +x face) is no longer refused (it was
// FAILED_PRECONDITION): it fills like the closed cube. A bad fit is INVALID_ARGUMENT.
TEST(ErrorsTest, OpenMeshFillsAndABadFitIsInvalidArgument) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  std::string open = CubeObj();
  open.resize(open.size() - std::string("f 2 3 7\nf 2 7 6\n").size());
  v1::Session s;
  const grpc::Status created = client.Create(MeshScene("", open), &s);
  ASSERT_TRUE(created.ok()) << test::Describe(created);
  s = client.WaitBuilt(s.id());
  EXPECT_EQ(s.objects(0).particles(), 10 * 10 * 10);
  ASSERT_EQ(s.warnings_size(), 1);
  EXPECT_THAT(s.warnings(0), HasSubstr("objects[0].mesh: "));
  EXPECT_THAT(s.warnings(0), HasSubstr("open"));
  v1::Scene fitted = MeshScene("", CubeObj());
  fitted.mutable_objects(0)->mutable_transform()->mutable_fit()->set_size(0);
  EXPECT_CODE(client.Create(fitted, &s), INVALID_ARGUMENT,
              "objects[0].transform.fit: not with scale or scale_xyz");
  EXPECT_CODE(client.Create(fitted, &s), INVALID_ARGUMENT,
              "objects[0].transform.fit.size: 0 must be > 0");
  fitted.mutable_objects(0)->mutable_transform()->clear_scale();
  fitted.mutable_objects(0)->mutable_transform()->mutable_fit()->set_size(0.2);
  ASSERT_TRUE(client.Create(fitted, &s).ok());
  EXPECT_EQ(client.WaitBuilt(s.id()).objects(0).particles(), 10 * 10 * 10);
}

TEST(ErrorsTest, BadStreamAndListRequests) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 3;
  const std::string id = client.MustCreate(MakeScene(spec));
  client.WaitFinished(id);
  EXPECT_CODE(client.Stream(test::StreamRequest(id, -1), nullptr), INVALID_ARGUMENT, "from_frame");
  EXPECT_CODE(client.Stream(test::StreamRequest(id, 0, -1, -2), nullptr), INVALID_ARGUMENT, "stride");
  EXPECT_CODE(client.Stream(test::StreamRequest(id, 2, 1), nullptr), INVALID_ARGUMENT, "to_frame");
  EXPECT_CODE(client.Stream(test::StreamRequest(id, 4), nullptr), OUT_OF_RANGE,
              "from_frame: 4 is past the session's last frame 3");
  v1::StreamFramesRequest r = test::StreamRequest(id);
  r.mutable_content();  // set, but asks for nothing
  EXPECT_CODE(client.Stream(r, nullptr), INVALID_ARGUMENT, "content: asks for neither");
  r.mutable_content()->set_particles(true);
  r.mutable_content()->add_attributes(static_cast<v1::Output::Attribute>(9));
  EXPECT_CODE(client.Stream(r, nullptr), INVALID_ARGUMENT, "content.attributes[0]");

  v1::ListSessionsRequest list;
  v1::ListSessionsResponse out;
  for (const char* token : {"abc", "-1", "12x", " 3", "99999999999999999999999"}) {
    list.set_page_token(token);
    SCOPED_TRACE(token);
    EXPECT_CODE(client.List(list, &out), INVALID_ARGUMENT, "page_token");
  }
  list.clear_page_token();
  list.set_page_size(-1);
  EXPECT_CODE(client.List(list, &out), INVALID_ARGUMENT, "page_size");
  list.set_page_size(1001);
  EXPECT_CODE(client.List(list, &out), INVALID_ARGUMENT, "page_size");
  list.set_page_size(0);
  list.add_states(v1::SESSION_STATE_UNSPECIFIED);
  EXPECT_CODE(client.List(list, &out), INVALID_ARGUMENT, "states[0]");
}

TEST(ErrorsTest, ListSessionsFiltersAndPaginates) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec;
  spec.frames = 2;
  // Created in this order: c0 .. c4. c0 and c2 complete; the others stay paused.
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    const bool run = i == 0 || i == 2;
    ids.push_back(client.MustCreate(MakeScene(spec), !run,
                                    {{"team", i % 2 ? "odd" : "even"}, {"n", std::to_string(i)}}));
    if (run) client.WaitFinished(ids.back());
  }
  // Pages of 2: newest first, every session once.
  std::vector<std::string> seen;
  v1::ListSessionsRequest r;
  r.set_page_size(2);
  int pages = 0;
  do {
    v1::ListSessionsResponse page;
    ASSERT_TRUE(client.List(r, &page).ok());
    ++pages;
    EXPECT_LE(page.sessions_size(), 2);
    for (const v1::Session& s : page.sessions()) seen.push_back(s.id());
    r.set_page_token(page.next_page_token());
    ASSERT_LE(pages, 5);
  } while (!r.page_token().empty());
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(seen, (std::vector<std::string>{ids[4], ids[3], ids[2], ids[1], ids[0]}));

  const auto list = [&](const v1::ListSessionsRequest& req) {
    v1::ListSessionsResponse out;
    EXPECT_TRUE(client.List(req, &out).ok());
    std::vector<std::string> got;
    for (const v1::Session& s : out.sessions()) got.push_back(s.id());
    EXPECT_EQ(out.next_page_token(), "");
    return got;
  };
  v1::ListSessionsRequest by_state;
  by_state.add_states(v1::COMPLETED);
  EXPECT_EQ(list(by_state), (std::vector<std::string>{ids[2], ids[0]}));
  by_state.add_states(v1::PAUSED);
  EXPECT_EQ(list(by_state).size(), 5u);
  v1::ListSessionsRequest by_label;
  (*by_label.mutable_labels())["team"] = "odd";
  EXPECT_EQ(list(by_label), (std::vector<std::string>{ids[3], ids[1]}));
  (*by_label.mutable_labels())["n"] = "3";
  EXPECT_EQ(list(by_label), (std::vector<std::string>{ids[3]}));
  (*by_label.mutable_labels())["n"] = "2";
  EXPECT_TRUE(list(by_label).empty());
  v1::ListSessionsRequest both;
  both.add_states(v1::COMPLETED);
  (*both.mutable_labels())["team"] = "even";
  EXPECT_EQ(list(both), (std::vector<std::string>{ids[2], ids[0]}));
  // A filtered page: page_size 1 over the 3 even sessions.
  (*r.mutable_labels())["team"] = "even";
  r.set_page_size(1);
  r.clear_page_token();
  seen.clear();
  pages = 0;
  do {
    v1::ListSessionsResponse page;
    ASSERT_TRUE(client.List(r, &page).ok());
    ++pages;
    for (const v1::Session& s : page.sessions()) seen.push_back(s.id());
    r.set_page_token(page.next_page_token());
    ASSERT_LE(pages, 5);
  } while (!r.page_token().empty());
  EXPECT_EQ(seen, (std::vector<std::string>{ids[4], ids[2], ids[0]}));
}


// Small scenes that ask for big work answer at once, before any particle is sampled (the
// daemon runs in this process: SamplerRuns() is its counter), and the daemon keeps serving.
TEST(ErrorsTest, HostileScenesAreRefusedBeforeSampling) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  struct Case {
    const char* json;
    grpc::StatusCode code;
    const char* message;
  } cases[] = {
      {test::kHugeBoxScene, grpc::RESOURCE_EXHAUSTED,
       "objects[0].sampling: about 126506008 particles (estimate) above the limit 20000000"},
      {test::kEmbeddedCubeScene, grpc::RESOURCE_EXHAUSTED,
       "objects[0]: the lattice at spacing 0.000488281 m has 6270219584 cells"},
      {test::kNffOutsideScene, grpc::INVALID_ARGUMENT,
       "objects[0]: its transformed bounding box [-5 -5 -5] to [5 5 5] m reaches outside the domain"},
  };
  v1::Session s;
  for (const Case& c : cases) {
    v1::Scene scene;
    ASSERT_TRUE(ParseSceneJson(c.json, "hostile", &scene).ok());
    const std::int64_t before = SamplerRuns();
    const grpc::Status st = client.Create(scene, &s);
    EXPECT_EQ(st.error_code(), c.code) << st.error_message();
    EXPECT_THAT(st.error_message(), HasSubstr(c.message));
    EXPECT_EQ(SamplerRuns(), before) << c.message;
  }
  EXPECT_TRUE(client.Create(MakeScene(test::TwoBoxes()), &s, true).ok());
}

}  // namespace
}  // namespace mpm
