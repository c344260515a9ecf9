// A daemon's peers (service/peers.h): --peers parsing, and ListSessions on a daemon with peers
// answering the caller's sessions of every node, merged newest first, paginated and filtered
// across nodes, only the caller's with tokens, and naming the peers that are down, that hang
// past --peer-timeout-ms, or that it cannot reach over TLS. Real daemons on loopback.
#include "service/peers.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "channel/metadata.h"
#include "daemon_fixture.h"
#include "support/process.h"
#include "support/test_certificates.h"

namespace mpm {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using namespace std::chrono_literals;
using test::Client;
using test::MakeScene;
using test::SceneSpec;
namespace fs = std::filesystem;

TEST(ParsePeersTest, NodesAndAddresses) {
  std::vector<PeerAddress> peers;
  ASSERT_TRUE(ParsePeers(" n1=mpmd-1:50051, n2 = 10.0.0.2:50051 ,,n3=dns:///mpmd-3:7000", &peers).ok());
  ASSERT_EQ(peers.size(), 3u);
  EXPECT_EQ(peers[0].node, "n1");
  EXPECT_EQ(peers[0].address, "mpmd-1:50051");
  EXPECT_EQ(peers[1].node, "n2");
  EXPECT_EQ(peers[1].address, "10.0.0.2:50051");
  EXPECT_EQ(peers[2].address, "dns:///mpmd-3:7000");
  ASSERT_TRUE(ParsePeers("", &peers).ok());
  EXPECT_TRUE(peers.empty());

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"n1", "--peers: \"n1\" is not node=host:port"},
      {"n1=a:1,N2=b:2", "--peers: \"N2\" is not a node id"},
      {"=a:1", "--peers: \"\" is not a node id"},
      {"n1=", "--peers: node n1 has no address"},
      {"n1=a:1,n1=b:2", "--peers: node n1 is given twice"},
  };
  for (const auto& [spec, text] : bad) {
    const Status s = ParsePeers(spec, &peers);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << spec;
    EXPECT_THAT(s.message(), HasSubstr(text)) << spec;
  }
}

std::vector<std::string> Ids(const v1::ListSessionsResponse& r) {
  std::vector<std::string> out;
  for (const v1::Session& s : r.sessions()) out.push_back(s.id());
  return out;
}

// The caller's whole list through `client` (every page of `page_size`), and the union of the
// pages' unreachable nodes.
std::vector<std::string> ListAll(Client& client, v1::ListSessionsRequest request,
                                 std::vector<std::string>* unreachable = nullptr) {
  std::vector<std::string> ids;
  do {
    v1::ListSessionsResponse r;
    const grpc::Status st = client.List(request, &r);
    EXPECT_TRUE(st.ok()) << test::Describe(st);
    if (!st.ok()) break;
    for (const std::string& id : Ids(r)) ids.push_back(id);
    if (unreachable)
      for (const std::string& n : r.unreachable_nodes())
        if (std::find(unreachable->begin(), unreachable->end(), n) == unreachable->end()) unreachable->push_back(n);
    request.set_page_token(r.next_page_token());
  } while (!request.page_token().empty());
  return ids;
}

// Daemons n2 and n3 (no peers), then n1 with both as peers plus the extra peers given. n1's
// --peers names n1 itself too, at an address where nobody listens: it is skipped (every node
// of a cluster takes the same list), or every list would name n1 unreachable.
class PeersTest : public ::testing::Test {
 protected:
  void Start(DaemonOptions base = test::TestOptions(), const std::string& extra_peers = "") {
    for (const char* node : {"n2", "n3"}) {
      DaemonOptions o = base;
      o.node_id = node;
      others_.push_back(test::StartDaemon(o));
      ASSERT_TRUE(others_.back());
    }
    DaemonOptions o = base;
    o.node_id = "n1";
    o.peers.peers = "n1=127.0.0.1:1,n2=127.0.0.1:" + std::to_string(others_[0]->port()) +
                    ",n3=127.0.0.1:" + std::to_string(others_[1]->port()) + extra_peers;
    o.peers.timeout = peer_timeout_;
    front_ = test::StartDaemon(o);
    ASSERT_TRUE(front_);
  }
  int port(int node) const { return node == 1 ? front_->port() : others_[node - 2]->port(); }

  std::chrono::milliseconds peer_timeout_{2000};
  std::vector<std::unique_ptr<Daemon>> others_;
  std::unique_ptr<Daemon> front_;
};

TEST_F(PeersTest, ListOnADaemonWithPeersShowsEveryNodesSessionsNewestFirst) {
  Start();
  Client n1(port(1)), n2(port(2)), n3(port(3));
  std::vector<std::string> created;  // oldest first
  for (int round = 0; round < 2; ++round)
    for (Client* c : {&n2, &n1, &n3}) created.push_back(c->MustCreate(MakeScene(SceneSpec{}), true));
  const std::vector<std::string> newest_first(created.rbegin(), created.rend());

  std::vector<std::string> unreachable;
  EXPECT_THAT(ListAll(n1, {}, &unreachable), ElementsAreArray(newest_first));
  EXPECT_THAT(unreachable, IsEmpty());  // n1's own entry was not asked
  // Pages of 4 then 2, the second page's token read by the same front.
  v1::ListSessionsRequest paged;
  paged.set_page_size(4);
  v1::ListSessionsResponse first;
  ASSERT_TRUE(n1.List(paged, &first).ok());
  EXPECT_THAT(Ids(first), ElementsAre(newest_first[0], newest_first[1], newest_first[2], newest_first[3]));
  EXPECT_THAT(ListAll(n1, paged), ElementsAreArray(newest_first));

  // A daemon without peers, and x-mpm-local on the front: their own sessions only.
  EXPECT_THAT(ListAll(n2, {}), ElementsAre(created[3], created[0]));
  grpc::ClientContext c;
  n1.Prepare(&c);
  c.AddMetadata(kLocalMetadata, "1");
  v1::ListSessionsResponse local;
  ASSERT_TRUE(n1.stub()->ListSessions(&c, {}, &local).ok());
  EXPECT_THAT(Ids(local), ElementsAre(created[4], created[1]));
}

TEST_F(PeersTest, FiltersApplyOnEveryNode) {
  Start();
  Client n1(port(1)), n2(port(2)), n3(port(3));
  SceneSpec spec;
  spec.frames = 1;
  const std::string done2 = n2.MustCreate(MakeScene(spec), false, {{"team", "fx"}});
  const std::string paused3 = n3.MustCreate(MakeScene(spec), true, {{"team", "fx"}});
  const std::string paused1 = n1.MustCreate(MakeScene(spec), true, {{"team", "sim"}});
  ASSERT_EQ(n2.WaitFinished(done2).state(), v1::COMPLETED);
  v1::ListSessionsRequest r;
  (*r.mutable_labels())["team"] = "fx";
  EXPECT_THAT(ListAll(n1, r), ElementsAre(paused3, done2));
  r.add_states(v1::PAUSED);
  EXPECT_THAT(ListAll(n1, r), ElementsAre(paused3));
  r.clear_labels();
  EXPECT_THAT(ListAll(n1, r), ElementsAre(paused1, paused3));
}

TEST_F(PeersTest, WithTokensACallerSeesOnlyItsOwnSessionsOnEveryNode) {
  const fs::path tokens = fs::temp_directory_path() / ("mpm_peers_tokens_" + std::to_string(::getpid()));
  std::ofstream(tokens) << "alice-secret-0123456789 alice\nbob-secret-0123456789 bob\n";
  DaemonOptions o = test::TestOptions();
  o.auth_tokens = tokens.string();
  Start(o);
  std::vector<std::string> alices, bobs;
  for (int node : {1, 2, 3}) {
    Client alice(port(node), "alice-secret-0123456789"), bob(port(node), "bob-secret-0123456789");
    alices.insert(alices.begin(), alice.MustCreate(MakeScene(SceneSpec{}), true));
    if (node != 2) bobs.insert(bobs.begin(), bob.MustCreate(MakeScene(SceneSpec{}), true));
  }
  Client alice(port(1), "alice-secret-0123456789"), bob(port(1), "bob-secret-0123456789");
  EXPECT_THAT(ListAll(alice, {}), ElementsAreArray(alices));
  EXPECT_THAT(ListAll(bob, {}), ElementsAreArray(bobs));
  // Without a token the front refuses before asking anyone.
  Client anonymous(port(1));
  v1::ListSessionsResponse r;
  EXPECT_CODE(anonymous.List({}, &r), UNAUTHENTICATED, "authorization");
  fs::remove(tokens);
}

TEST_F(PeersTest, PeersThatAreDownOrHangAreNamedAndTheOthersListed) {
  // n4: nobody listens. n5: accepts connections but never speaks HTTP/2 (a hung host). n6: a
  // name that does not resolve (a pod not started yet): the daemon starts all the same.
  const int silent = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(silent, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(listen(silent, 16), 0);
  socklen_t len = sizeof(addr);
  getsockname(silent, reinterpret_cast<sockaddr*>(&addr), &len);
  peer_timeout_ = 500ms;
  Start(test::TestOptions(), ",n4=127.0.0.1:" + std::to_string(testing::FreePort()) +
                                 ",n5=127.0.0.1:" + std::to_string(ntohs(addr.sin_port)) +
                                 ",n6=no-such-host.invalid:50051");
  Client n1(port(1)), n2(port(2)), n3(port(3));
  const std::string a = n1.MustCreate(MakeScene(SceneSpec{}), true);
  const std::string b = n2.MustCreate(MakeScene(SceneSpec{}), true);
  const std::string c = n3.MustCreate(MakeScene(SceneSpec{}), true);
  for (int i = 0; i < 2; ++i) {  // the second time the channels are known to be down
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::string> unreachable;
    EXPECT_THAT(ListAll(n1, {}, &unreachable), ElementsAre(c, b, a));
    EXPECT_THAT(unreachable, ElementsAre("n4", "n5", "n6"));
    const auto took = std::chrono::steady_clock::now() - t0;
    if (i == 0) EXPECT_GE(took, 400ms);  // it waited for n5, up to the peer timeout
    EXPECT_LT(took, 5s);                 // and not much more
  }
  // A node that goes down is named; its sessions answer UNAVAILABLE naming it at the front.
  others_[1].reset();
  std::vector<std::string> unreachable;
  EXPECT_THAT(ListAll(n1, {}, &unreachable), ElementsAre(b, a));
  EXPECT_THAT(unreachable, ElementsAre("n3", "n4", "n5", "n6"));
  v1::Session s;
  EXPECT_CODE(n1.Get(c, &s), UNAVAILABLE,
              "session " + c + " belongs to node n3, which is not reachable through this front");
  close(silent);
}

TEST_F(PeersTest, PeersOverTlsAndMutualTls) {
  REQUIRE_CERTS();
  DaemonOptions o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  o.tls_key = certs.File("server.key");
  o.tls_client_ca = certs.File("ca.pem");  // every node requires client certificates
  o.peers.tls = {certs.File("ca.pem"), certs.File("client.pem"), certs.File("client.key")};
  Start(o);
  Client n1(port(1), "", test::Tls(certs, "ca", "client")), n2(port(2), "", test::Tls(certs, "ca", "client"));
  const std::string a = n1.MustCreate(MakeScene(SceneSpec{}), true);
  const std::string b = n2.MustCreate(MakeScene(SceneSpec{}), true);
  std::vector<std::string> unreachable;
  EXPECT_THAT(ListAll(n1, {}, &unreachable), ElementsAre(b, a));
  EXPECT_THAT(unreachable, IsEmpty());

  // A front without the client certificate, or plaintext to TLS peers: they are unreachable.
  for (const ClientTls& tls : {ClientTls{certs.File("ca.pem"), "", ""}, ClientTls{}}) {
    DaemonOptions f = o;
    f.node_id = "n9";
    f.peers.peers = "n2=127.0.0.1:" + std::to_string(port(2));
    f.peers.tls = tls;
    auto front = test::StartDaemon(f);
    ASSERT_TRUE(front);
    Client n9(front->port(), "", test::Tls(certs, "ca", "client"));
    unreachable.clear();
    EXPECT_THAT(ListAll(n9, {}, &unreachable), IsEmpty());
    EXPECT_THAT(unreachable, ElementsAre("n2"));
  }
  // Bad peer TLS files fail the start, naming the flag.
  DaemonOptions bad = o;
  bad.peers.tls = {"/nonexistent/ca.pem", "", ""};
  std::unique_ptr<Daemon> refused;
  EXPECT_THAT(Daemon::Start(bad, &refused).message(), HasSubstr("--peer-tls-ca: cannot read /nonexistent/ca.pem"));
  bad.peers.tls = {certs.File("ca.pem"), certs.File("client.pem"), ""};
  EXPECT_THAT(Daemon::Start(bad, &refused).message(), HasSubstr("--peer-tls-cert and --peer-tls-key"));
}

}  // namespace
}  // namespace mpm
