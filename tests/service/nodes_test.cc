// Many daemons, one service (README "Many daemons"): session ids carry the daemon's node, a
// call for another node's session answers UNAVAILABLE naming the node (never NOT_FOUND), and
// the x-mpm-session metadata of session-scoped calls is checked (and, when asked, required).
// Real daemons on loopback.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "channel/metadata.h"
#include "daemon_fixture.h"
#include "session/session_id.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace std::chrono_literals;
using test::Client;
using test::MakeScene;
using test::SceneSpec;

DaemonOptions NodeOptions(const std::string& node) {
  DaemonOptions o = test::TestOptions();
  o.node_id = node;
  return o;
}

// Every session-scoped RPC for `id`: their statuses, in the order Get, Pause, Resume, Cancel,
// Delete, StreamFrames, GetFrame, WatchSession.
std::vector<grpc::Status> EverySessionCall(Client& client, const std::string& id) {
  std::vector<grpc::Status> out;
  v1::Session s;
  out.push_back(client.Get(id, &s));
  out.push_back(client.Pause(id, &s));
  out.push_back(client.Resume(id, &s));
  out.push_back(client.Cancel(id, &s));
  out.push_back(client.Delete(id));
  out.push_back(client.Stream(test::StreamRequest(id), nullptr));
  v1::GetFrameRequest r;
  r.set_session_id(id);
  v1::GetFrameResponse f;
  out.push_back(client.GetFrame(r, &f));
  grpc::ClientContext c;
  auto reader = client.Watch(id, &c);
  v1::SessionEvent e;
  EXPECT_FALSE(reader->Read(&e));
  out.push_back(reader->Finish());
  return out;
}

TEST(NodesTest, SessionIdsCarryTheNodeId) {
  auto daemon = test::StartDaemon(NodeOptions("n1"));
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(SceneSpec{}), /*start_paused=*/true);
  EXPECT_THAT(id, StartsWith("s-n1-"));
  EXPECT_EQ(SessionIdNode(id), "n1");
  EXPECT_EQ(client.MustGet(id).id(), id);

  // Without --node-id: the host name's.
  auto unnamed = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(unnamed);
  Client other(unnamed->port());
  EXPECT_EQ(SessionIdNode(other.MustCreate(MakeScene(SceneSpec{}), true)), DefaultNodeId());

  DaemonOptions bad = NodeOptions("N_1");
  std::unique_ptr<Daemon> refused;
  const Status s = Daemon::Start(bad, &refused);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("--node-id: \"N_1\" is not a node id"));
}

TEST(NodesTest, AnotherNodesSessionIsUnavailableNamingTheNode) {
  auto daemon = test::StartDaemon(NodeOptions("n1"));
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string foreign = "s-n2-0123456789ab";
  for (const grpc::Status& st : EverySessionCall(client, foreign))
    EXPECT_CODE(st, UNAVAILABLE,
                "session s-n2-0123456789ab belongs to node n2, which is not reachable through this front");
  // This node's unknown ids and old-style ids (this node's too): NOT_FOUND as ever.
  for (const std::string id : {"s-n1-0123456789ab", "s-0123456789ab"})
    for (const grpc::Status& st : EverySessionCall(client, id)) EXPECT_CODE(st, NOT_FOUND, id);
}

TEST(NodesTest, TokensComeFirstForAnotherNodesSession) {
  const std::string tokens = (std::filesystem::temp_directory_path() /
                              ("mpm_nodes_tokens_" + std::to_string(::getpid()))).string();
  std::ofstream(tokens) << "alice-secret-0123456789 alice\n";
  DaemonOptions o = NodeOptions("n1");
  o.auth_tokens = tokens;
  auto daemon = test::StartDaemon(o);
  ASSERT_TRUE(daemon);
  Client anonymous(daemon->port()), alice(daemon->port(), "alice-secret-0123456789");
  v1::Session s;
  EXPECT_CODE(anonymous.Get("s-n2-0123456789ab", &s), UNAUTHENTICATED, "authorization");
  EXPECT_CODE(alice.Get("s-n2-0123456789ab", &s), UNAVAILABLE, "belongs to node n2");
  std::filesystem::remove(tokens);
}

// A GetSession with the given x-mpm-session values (none: no metadata).
grpc::Status GetWithMetadata(Client& client, const std::string& id, const std::vector<std::string>& values) {
  grpc::ClientContext c;
  client.Prepare(&c);
  for (const std::string& v : values) c.AddMetadata(kSessionMetadata, v);
  v1::GetSessionRequest r;
  r.set_session_id(id);
  v1::Session out;
  return client.stub()->GetSession(&c, r, &out);
}

TEST(NodesTest, SessionMetadataMustNameTheRequestsSession) {
  auto daemon = test::StartDaemon(NodeOptions("n1"));
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(SceneSpec{}), true);
  EXPECT_TRUE(GetWithMetadata(client, id, {}).ok());  // optional by default
  EXPECT_TRUE(GetWithMetadata(client, id, {id}).ok());
  EXPECT_CODE(GetWithMetadata(client, id, {"s-n1-000000000000"}), INVALID_ARGUMENT,
              "x-mpm-session metadata \"s-n1-000000000000\" is not the request's session_id \"" + id + "\"");
  EXPECT_CODE(GetWithMetadata(client, id, {id, "other"}), INVALID_ARGUMENT, "\"other\" is not");
}

TEST(NodesTest, RequiredSessionMetadata) {
  DaemonOptions o = NodeOptions("n1");
  o.service.require_session_metadata = true;
  auto daemon = test::StartDaemon(o);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  // The calls that name no session need none.
  const std::string id = client.MustCreate(MakeScene(SceneSpec{}), true);
  v1::ListSessionsResponse list;
  ASSERT_TRUE(client.List({}, &list).ok());
  EXPECT_EQ(list.sessions_size(), 1);
  // Every session-scoped one does.
  for (const grpc::Status& st : EverySessionCall(client, id))
    EXPECT_CODE(st, INVALID_ARGUMENT,
                "missing \"x-mpm-session: <session id>\" metadata: this daemon (--require-session-metadata)");
  EXPECT_TRUE(GetWithMetadata(client, id, {id}).ok());
  // An id no metadata value can carry (not printable ASCII) needs none: it is just unknown.
  EXPECT_CODE(GetWithMetadata(client, "s-\xc3\xa9", {}), NOT_FOUND, "not found");
}

}  // namespace
}  // namespace mpm
