// TLS, mutual TLS and bearer tokens through a real daemon, with certificates the test makes
// with openssl (a CA, a server certificate for 127.0.0.1 / localhost, a client certificate,
// and a second CA nobody trusts): plaintext against TLS fails, mTLS without a trusted client
// certificate fails, missing or wrong tokens are UNAUTHENTICATED, and one client can neither
// see nor touch another's sessions. Also the start-up errors for bad TLS and token files.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"
#include "support/test_certificates.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using test::Client;
using test::MakeScene;
using test::SceneSpec;
using test::Certificates;
using test::Tls;
namespace fs = std::filesystem;

// One cheap call with a short deadline.
grpc::Status Probe(Client& client) {
  v1::ListSessionsResponse out;
  grpc::ClientContext c;
  client.Prepare(&c, 3s);
  return client.stub()->ListSessions(&c, v1::ListSessionsRequest(), &out);
}

TEST(SecurityTest, TlsServesTrustingClientsOnly) {
  REQUIRE_CERTS();
  DaemonOptions o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  o.tls_key = certs.File("server.key");
  auto daemon = test::StartDaemon(o);
  ASSERT_TRUE(daemon);
  Client tls(daemon->port(), "", Tls(certs));
  EXPECT_TRUE(Probe(tls).ok()) << test::Describe(Probe(tls));
  SceneSpec spec;
  spec.frames = 2;
  const std::string id = tls.MustCreate(MakeScene(spec));
  EXPECT_EQ(tls.WaitFinished(id).state(), v1::COMPLETED);
  std::vector<test::ReceivedFrame> frames;
  EXPECT_TRUE(tls.Stream(test::StreamRequest(id), &frames).ok());
  EXPECT_EQ(frames.size(), 3u);
  Client by_name(daemon->port(), "", Tls(certs), "localhost");  // DNS:localhost
  EXPECT_TRUE(Probe(by_name).ok()) << test::Describe(Probe(by_name));
  // A client with a client certificate is fine too when none is asked for.
  Client with_cert(daemon->port(), "", Tls(certs, "ca", "client"));
  EXPECT_TRUE(Probe(with_cert).ok());

  Client plaintext(daemon->port());
  EXPECT_EQ(Probe(plaintext).error_code(), grpc::StatusCode::UNAVAILABLE);
  Client distrustful(daemon->port(), "", Tls(certs, "other_ca"));
  EXPECT_EQ(Probe(distrustful).error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST(SecurityTest, MutualTlsNeedsATrustedClientCertificate) {
  REQUIRE_CERTS();
  DaemonOptions o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  o.tls_key = certs.File("server.key");
  o.tls_client_ca = certs.File("ca.pem");
  auto daemon = test::StartDaemon(o);
  ASSERT_TRUE(daemon);
  Client good(daemon->port(), "", Tls(certs, "ca", "client"));
  EXPECT_TRUE(Probe(good).ok()) << test::Describe(Probe(good));
  Client no_cert(daemon->port(), "", Tls(certs));
  EXPECT_EQ(Probe(no_cert).error_code(), grpc::StatusCode::UNAVAILABLE);
  Client stranger(daemon->port(), "", Tls(certs, "ca", "stranger"));
  EXPECT_EQ(Probe(stranger).error_code(), grpc::StatusCode::UNAVAILABLE);
  Client plaintext(daemon->port());
  EXPECT_EQ(Probe(plaintext).error_code(), grpc::StatusCode::UNAVAILABLE);
}

class TokenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mpm_token_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "tokens") << "# token client\n\nalice-secret-0123456789 alice\n"
                                      "  bob-secret-0123456789   bob  \n";
    DaemonOptions o = test::TestOptions();
    o.auth_tokens = (dir_ / "tokens").string();
    daemon_ = test::StartDaemon(o);
    ASSERT_TRUE(daemon_);
  }
  void TearDown() override {
    daemon_.reset();
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::unique_ptr<Daemon> daemon_;
};

TEST_F(TokenTest, MissingOrWrongTokenIsUnauthenticated) {
  Client none(daemon_->port());
  grpc::Status st = Probe(none);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(st.error_message(), HasSubstr("missing \"authorization: Bearer <token>\""));
  Client wrong(daemon_->port(), "alice-secret-012345678X");
  st = Probe(wrong);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(st.error_message(), HasSubstr("unknown token"));
  v1::Session s;
  EXPECT_EQ(wrong.Create(MakeScene(SceneSpec{}), &s).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(wrong.Stream(test::StreamRequest("s-1"), nullptr).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  {
    grpc::ClientContext c;
    c.AddMetadata("authorization", "Basic alice-secret-0123456789");
    v1::ListSessionsResponse out;
    st = none.stub()->ListSessions(&c, {}, &out);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_THAT(st.error_message(), HasSubstr("Bearer"));
  }
  Client alice(daemon_->port(), "alice-secret-0123456789");
  EXPECT_TRUE(Probe(alice).ok());
  ASSERT_TRUE(alice.Create(MakeScene(SceneSpec{}), &s, true).ok());
  EXPECT_EQ(s.owner(), "alice");
  Client bob(daemon_->port(), "bob-secret-0123456789");  // spaces around the line's words
  ASSERT_TRUE(bob.Create(MakeScene(SceneSpec{}), &s, true).ok());
  EXPECT_EQ(s.owner(), "bob");
}

TEST_F(TokenTest, ClientsCannotSeeOrTouchEachOthersSessions) {
  Client alice(daemon_->port(), "alice-secret-0123456789"), bob(daemon_->port(), "bob-secret-0123456789");
  const std::string mine = alice.MustCreate(MakeScene(test::Endless()));
  const std::string bobs = bob.MustCreate(MakeScene(SceneSpec{}), true);
  alice.WaitForFrames(mine, 1);
  v1::Session s;
  const auto expect_not_found = [&](const grpc::Status& st) {
    EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND) << test::Describe(st);
    EXPECT_THAT(st.error_message(), HasSubstr("session \"" + mine + "\" not found"));
  };
  expect_not_found(bob.Get(mine, &s));
  expect_not_found(bob.Pause(mine, &s));
  expect_not_found(bob.Resume(mine, &s));
  expect_not_found(bob.Cancel(mine, &s));
  expect_not_found(bob.Delete(mine));
  expect_not_found(bob.Stream(test::StreamRequest(mine), nullptr));
  v1::GetFrameRequest r;
  r.set_session_id(mine);
  v1::GetFrameResponse f;
  expect_not_found(bob.GetFrame(r, &f));
  {
    grpc::ClientContext c;
    auto reader = bob.Watch(mine, &c);
    v1::SessionEvent e;
    EXPECT_FALSE(reader->Read(&e));
    expect_not_found(reader->Finish());
  }
  v1::ListSessionsResponse list;
  ASSERT_TRUE(bob.List({}, &list).ok());
  ASSERT_EQ(list.sessions_size(), 1);
  EXPECT_EQ(list.sessions(0).id(), bobs);
  ASSERT_TRUE(alice.List({}, &list).ok());
  ASSERT_EQ(list.sessions_size(), 1);
  EXPECT_EQ(list.sessions(0).id(), mine);
  // Untouched: still running, and alice can stop it.
  EXPECT_EQ(alice.MustGet(mine).state(), v1::RUNNING);
  ASSERT_TRUE(alice.Cancel(mine, &s).ok());
  EXPECT_EQ(s.state(), v1::CANCELLED);
  ASSERT_TRUE(alice.Delete(mine).ok());
  EXPECT_EQ(bob.MustGet(bobs).state(), v1::PAUSED);
}

TEST(SecurityTest, TlsWithTokens) {
  REQUIRE_CERTS();
  const fs::path tokens = fs::path(certs.File("tokens"));
  std::ofstream(tokens) << "carol-secret-0123456789 carol\n";
  DaemonOptions o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  o.tls_key = certs.File("server.key");
  o.auth_tokens = tokens.string();
  auto daemon = test::StartDaemon(o);
  ASSERT_TRUE(daemon);
  Client carol(daemon->port(), "carol-secret-0123456789", Tls(certs));
  v1::Session s;
  ASSERT_TRUE(carol.Create(MakeScene(SceneSpec{}), &s, true).ok());
  EXPECT_EQ(s.owner(), "carol");
  Client anonymous(daemon->port(), "", Tls(certs));
  EXPECT_EQ(Probe(anonymous).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST(SecurityTest, BadTlsAndTokenFilesFailToStart) {
  REQUIRE_CERTS();
  const auto start = [](const DaemonOptions& o) {
    std::unique_ptr<Daemon> d;
    const Status s = Daemon::Start(o, &d);
    EXPECT_FALSE(d) << "started anyway";
    return s;
  };
  DaemonOptions o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  Status s = start(o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("--tls-cert and --tls-key: give both or neither"));
  o.tls_key = certs.File("nothere.key");
  s = start(o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("--tls-key: cannot read"));
  o = test::TestOptions();
  o.tls_client_ca = certs.File("ca.pem");
  EXPECT_THAT(start(o).message(), HasSubstr("--tls-client-ca: needs --tls-cert and --tls-key"));
  // Keys that do not match their certificate.
  o = test::TestOptions();
  o.tls_cert = certs.File("server.pem");
  o.tls_key = certs.File("client.key");
  s = start(o);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("--listen"));

  const fs::path tokens = fs::path(certs.File("bad_tokens"));
  for (const auto& [text, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"short alice\n", ":1: token shorter than 16 characters"},
           {"# ok\nalice-secret-0123456789\n", ":2: expected \"token client-name\""},
           {"alice-secret-0123456789 alice extra\n", ":1: expected"},
           {"# nothing\n\n", "has no tokens"}}) {
    std::ofstream(tokens) << text;
    o = test::TestOptions();
    o.auth_tokens = tokens.string();
    s = start(o);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_THAT(s.message(), HasSubstr(message)) << text;
    EXPECT_THAT(s.message(), HasSubstr("--auth-tokens: "));
  }
  o.auth_tokens = certs.File("none");
  EXPECT_THAT(start(o).message(), HasSubstr("--auth-tokens: cannot read"));
}

}  // namespace
}  // namespace mpm
