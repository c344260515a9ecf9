// Request bytes that do not parse (issue 17): ParseRequest's messages for invalid UTF-8, cut
// messages, flipped bytes and deep nesting; and through a real daemon on loopback, raw bytes
// sent with grpc::GenericStub answer INVALID_ARGUMENT with that message (unary and streaming
// methods, after authentication), unknown methods still UNIMPLEMENTED, and the same channel
// goes on serving.
#include <future>
#include <string>

#include <gmock/gmock.h>
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"
#include "service/request_parse.h"
#include "support/test_files.h"

namespace mpm {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using test::Client;

grpc::ByteBuffer Bytes(const std::string& data) {
  grpc::Slice slice(data);
  return grpc::ByteBuffer(&slice, 1);
}

// A CreateSession request for the test scene, serialized, with its scene named `name`.
std::string RequestBytes(const std::string& name = "test") {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = test::MakeScene(test::SceneSpec{});
  request.mutable_scene()->mutable_objects(0)->set_name(name);
  return request.SerializeAsString();
}

// `data` with its first "needle" replaced by `with` (same length).
std::string Replaced(std::string data, const std::string& needle, const std::string& with) {
  const std::size_t at = data.find(needle);
  EXPECT_NE(at, std::string::npos);
  return data.replace(at, needle.size(), with);
}

// ParseRequest's message for `data` as a CreateSessionRequest ("" when it parses).
std::string Problem(const std::string& data) {
  v1::CreateSessionRequest request;
  const Status s = ParseRequest(Bytes(data), &request);
  if (s.ok()) return "";
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  return s.message();
}

std::string Prefix(std::size_t bytes) {
  return "request: cannot parse mpm.v1.CreateSessionRequest (" + std::to_string(bytes) + " bytes): ";
}

TEST(RequestParseTest, GoodBytesParse) {
  v1::CreateSessionRequest request;
  ASSERT_TRUE(ParseRequest(Bytes(RequestBytes("box")), &request).ok());
  EXPECT_EQ(request.scene().objects(0).name(), "box");
}

TEST(RequestParseTest, InvalidUtf8NamesTheField) {
  const std::string data = Replaced(RequestBytes("zz-name"), "zz", "\xc3\x28");
  EXPECT_EQ(Problem(data), Prefix(data.size()) + "scene.objects[0].name: invalid UTF-8 in a string field");
}

TEST(RequestParseTest, CutMessageNamesTheFieldCut) {
  const std::string whole = RequestBytes();
  const std::string data = whole.substr(0, whole.size() - 3);
  // Field 1 (scene) holds everything: it is what the cut shortens.
  EXPECT_THAT(Problem(data), StartsWith(Prefix(data.size()) + "scene: "));
  EXPECT_THAT(Problem(data), HasSubstr(" left (cut short?)"));
}

TEST(RequestParseTest, FlippedAndGarbageBytes) {
  std::string data = RequestBytes();
  data[0] = static_cast<char>(0x0F);  // field 1 with wire type 7
  EXPECT_EQ(Problem(data), Prefix(data.size()) + "byte 0: invalid wire type 7 (field 1)");
  const std::string garbage(16, '\xff');
  EXPECT_EQ(Problem(garbage), Prefix(16) + "byte 0: invalid field tag");
}

TEST(RequestParseTest, DeepNestingIsRefused) {
  // 200 unknown groups (field 9) inside one another: past protobuf's depth limit of 100.
  std::string data;
  for (int i = 0; i < 200; ++i) data += '\x4b';  // field 9, start group
  for (int i = 0; i < 200; ++i) data += '\x4c';  // field 9, end group
  EXPECT_EQ(Problem(data), Prefix(data.size()) + "(field 9): group not closed or nested too deeply");
}

// Raw bytes to a method of mpm.v1.Simulation through grpc::GenericStub.
grpc::Status CallRaw(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                     const std::string& data, const std::string& token = "") {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  test::Prepare(&context, token);
  const grpc::ByteBuffer request = Bytes(data);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, "/mpm.v1.Simulation/" + method, grpc::StubOptions(), &request, &response,
                 [&done](grpc::Status s) { done.set_value(std::move(s)); });
  return done.get_future().get();
}

TEST(RequestParseTest, DaemonAnswersInvalidArgumentAndGoesOnServing) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string bad = Replaced(RequestBytes("zz-name"), "zz", "\xc3\x28");
  EXPECT_CODE(CallRaw(client.channel(), "CreateSession", bad), INVALID_ARGUMENT,
              Prefix(bad.size()) + "scene.objects[0].name: invalid UTF-8 in a string field");
  // The same channel, at once: a good request through the same path, then the generated stub.
  EXPECT_TRUE(CallRaw(client.channel(), "CreateSession", RequestBytes()).ok());
  v1::Session s;
  EXPECT_CODE(client.Get("s-none", &s), NOT_FOUND, "s-none");
  // Every method parses its own request, streaming ones too.
  const std::string garbage(16, '\xff');
  EXPECT_CODE(CallRaw(client.channel(), "GetFrame", garbage), INVALID_ARGUMENT,
              "request: cannot parse mpm.v1.GetFrameRequest (16 bytes): byte 0: invalid field tag");
  EXPECT_CODE(CallRaw(client.channel(), "WatchSession", garbage), INVALID_ARGUMENT,
              "request: cannot parse mpm.v1.WatchSessionRequest (16 bytes)");
  EXPECT_CODE(CallRaw(client.channel(), "NoSuchMethod", garbage), UNIMPLEMENTED, "");
  EXPECT_TRUE(client.MustCreate(test::MakeScene(test::SceneSpec{})).size() > 0);
}

TEST(RequestParseTest, AuthenticationComesFirst) {
  test::TestDir dir("request_parse");
  std::ofstream(dir.path() / "tokens") << "alice-token-0123456789 alice\n";
  DaemonOptions options = test::TestOptions();
  options.auth_tokens = (dir.path() / "tokens").string();
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client alice(daemon->port(), "alice-token-0123456789");
  const std::string garbage(16, '\xff');
  EXPECT_CODE(CallRaw(alice.channel(), "CreateSession", garbage), UNAUTHENTICATED, "authorization");
  EXPECT_CODE(CallRaw(alice.channel(), "CreateSession", garbage, "alice-token-0123456789"),
              INVALID_ARGUMENT, Prefix(16));
}

}  // namespace
}  // namespace mpm
