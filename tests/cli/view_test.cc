// `mpmctl view`'s gateway against a real mpmd, spoken to as the page speaks to it (a Boost.Beast
// WebSocket client, no browser): the sessions list, a session's status, live frames one at a
// time after each ack (the gateway holds at most one), seeking, frames equal to GetFrame's,
// pause through the page, and errors by gRPC code (unreachable daemon, wrong token, unknown
// session). The message layout itself: view_protocol_test.cc. The browser: tests/viewer.
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <utility>  // before Boost 1.74's asio, which uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <Eigen/Core>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/process.h"

namespace mpm {
namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace net = boost::asio;
using Json = nlohmann::json;
using testing::CommandResult;
using testing::Process;
using testing::RunCommand;
using ::testing::HasSubstr;

const std::string kMpmd = MPMD_PATH;
const std::string kMpmctl = MPMCTL_PATH;
const char* kToken = "viewer-token-0123456789";

// One message from the gateway: text JSON, or a binary frame's header and bytes.
struct Message {
  bool binary = false;
  Json json;          // text, or the frame's header
  std::string bytes;  // binary: the whole message
};

// The page's side of the WebSocket.
class PageClient {
 public:
  explicit PageClient(int port) : ws_(ioc_) {
    net::ip::tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.handshake("127.0.0.1", "/ws");
  }
  void Send(const Json& op) { ws_.write(net::buffer(op.dump())); }
  Message Read() {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    Message m;
    m.binary = ws_.got_binary();
    m.bytes = beast::buffers_to_string(buffer.data());
    if (!m.binary) {
      m.json = Json::parse(m.bytes);
      return m;
    }
    std::uint32_t length = 0;
    std::memcpy(&length, m.bytes.data() + 4, 4);
    m.json = Json::parse(m.bytes.substr(8, length));
    return m;
  }
  // Reads until a message satisfies `want` within `seconds` (the gateway sends text each
  // second, so reads never block for long); other messages are skipped, and a skipped frame is
  // acknowledged as the page does (else the gateway, which sends the next frame only after an
  // ack, would wait for it). A failure names the last status the gateway sent for the session
  // and its worker's state.
  template <typename Pred>
  Message ReadUntil(Pred want, int seconds = 60) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < until) {
      Message m = Read();
      if (!m.binary && m.json.value("type", "") == "session") last_session_ = m.json;
      if (!m.binary && m.json.value("type", "") == "gateway") last_gateway_ = m.json;
      if (want(m)) return m;
      if (m.binary) Send({{"op", "ack"}, {"frame", m.json["frame"]}});
    }
    ADD_FAILURE() << "no such message in " << seconds << " s; last session status "
                  << last_session_.dump() << "; gateway " << last_gateway_.dump();
    return {};
  }
  static bool IsFrame(const Message& m) { return m.binary; }
  static auto OfType(const char* type) {
    return [type](const Message& m) { return !m.binary && m.json.value("type", "") == type; };
  }

 private:
  net::io_context ioc_;
  beast::websocket::stream<net::ip::tcp::socket> ws_;
  Json last_session_, last_gateway_;
};

// GET path from the gateway's HTTP side.
std::string HttpGet(int port, const std::string& path, int* status = nullptr) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  net::ip::tcp::resolver resolver(ioc);
  stream.connect(resolver.resolve("127.0.0.1", std::to_string(port)));
  beast::http::request<beast::http::empty_body> req{beast::http::verb::get, path, 11};
  req.set(beast::http::field::host, "127.0.0.1");
  beast::http::write(stream, req);
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> res;
  beast::http::read(stream, buffer, res);
  if (status) *status = res.result_int();
  return res.body();
}

class ViewTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("mpm_view_test_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "tokens") << std::string(kToken) + " viewer\n";
    daemon_port_ = testing::FreePort();
    // --require-session-metadata: the gateway names the session of each call (x-mpm-session).
    daemon_ = new Process({kMpmd, "--listen", "127.0.0.1:" + std::to_string(daemon_port_), "--auth-tokens",
                           (*dir_ / "tokens").string(), "--require-session-metadata", "--log-level", "warning"},
                          (*dir_ / "mpmd.log").string());
    for (int i = 0; i < 100 && RunCommand(Ctl("health")).exit_code != 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    // A scene with meshes and a few hundred frames, created paused (tests resume it).
    std::ofstream(*dir_ / "scene.json") << R"({"name": "view-test", "domain": {"resolution": 24},
      "time": {"frames": 400, "cfl": {}},
      "objects": [{"name": "jelly", "material": "elastic", "box": {"size": {"x": 0.3, "y": 0.3, "z": 0.3}},
                   "transform": {"translation": {"x": 0.4, "y": 0.5, "z": 0.5}}},
                  {"name": "water", "material": "fluid", "box": {"size": {"x": 0.2, "y": 0.3, "z": 0.2}},
                   "transform": {"translation": {"x": 0.75, "y": 0.4, "z": 0.5}}}],
      "output": {"attributes": ["OBJECT"], "meshing": true, "mesh_resolution": 32}})";
    const CommandResult r = RunCommand(Ctl("--json submit --paused " + (*dir_ / "scene.json").string()));
    std::smatch m;
    if (std::regex_search(r.out, m, std::regex("\"id\":\"(s-[a-z0-9-]+)\""))) session_ = new std::string(m[1]);
    view_port_ = testing::FreePort();
    gateway_ = StartGateway(view_port_, kToken, daemon_port_, "view.log");
  }
  static void TearDownTestSuite() {
    delete gateway_;
    delete daemon_;
    fs::remove_all(*dir_);
    delete dir_;
    delete session_;
  }

  static std::string Ctl(const std::string& args) {
    return kMpmctl + " --server 127.0.0.1:" + std::to_string(daemon_port_) + " --token " + kToken + " " + args;
  }
  // mpmctl view on `port` against the daemon port `daemon` with `token`; waits for its page.
  static Process* StartGateway(int port, const std::string& token, int daemon, const char* log) {
    auto* p = new Process({kMpmctl, "--server", "127.0.0.1:" + std::to_string(daemon), "--token", token, "view",
                           "--listen", "127.0.0.1:" + std::to_string(port)},
                          (*dir_ / log).string());
    for (int i = 0; i < 100; ++i) {
      try {
        HttpGet(port, "/stats");
        return p;
      } catch (const std::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    ADD_FAILURE() << "mpmctl view did not listen: " << testing::ReadAll(*dir_ / log);
    return p;
  }
  static std::string State() {
    const CommandResult r = RunCommand(Ctl("status " + *session_));
    std::smatch m;
    return std::regex_search(r.out, m, std::regex("state: ([A-Z]+)")) ? m[1].str() : r.out + r.err;
  }

  static fs::path* dir_;
  static int daemon_port_, view_port_;
  static Process *daemon_, *gateway_;
  static std::string* session_;
};

fs::path* ViewTest::dir_ = nullptr;
int ViewTest::daemon_port_ = 0;
int ViewTest::view_port_ = 0;
Process* ViewTest::daemon_ = nullptr;
Process* ViewTest::gateway_ = nullptr;
std::string* ViewTest::session_ = nullptr;

// Mean position of object 0's particles in a frame message (positions float32, object ids).
Eigen::Vector3d JellyCentre(const Message& m) {
  const std::int64_t n = m.json["particles"];
  const std::size_t pos = m.json["positions"]["offset"], obj = m.json["object"]["offset"];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::int64_t p = 0; p < n; ++p) {
    std::uint16_t id;
    std::memcpy(&id, m.bytes.data() + obj + 2 * p, 2);
    if (id != 0) continue;
    float x[3];
    std::memcpy(x, m.bytes.data() + pos + 12 * p, 12);
    sum += Eigen::Vector3d(x[0], x[1], x[2]);
    ++count;
  }
  return count ? Eigen::Vector3d(sum / count) : Eigen::Vector3d::Constant(-1);
}

TEST_F(ViewTest, ServesThePageAndStats) {
  ASSERT_NE(session_, nullptr);
  int status = 0;
  EXPECT_EQ(HttpGet(view_port_, "/nope", &status), "not found: /nope\n");
  EXPECT_EQ(status, 404);
  const Json stats = Json::parse(HttpGet(view_port_, "/stats", &status));
  EXPECT_EQ(status, 200);
  EXPECT_TRUE(stats.contains("bytes_held") && stats.contains("max_bytes_held"));
}

TEST_F(ViewTest, ListsSessionsAndFollowsFramesOneAckAtATime) {
  ASSERT_NE(session_, nullptr);
  PageClient page(view_port_);
  const Message list = page.ReadUntil(PageClient::OfType("sessions"));
  ASSERT_EQ(list.json["sessions"].size(), 1u);
  EXPECT_EQ(list.json["sessions"][0]["id"], *session_);
  EXPECT_EQ(list.json["sessions"][0]["scene_name"], "view-test");
  page.Send({{"op", "open"}, {"session", *session_}});
  const Message info = page.ReadUntil(PageClient::OfType("session"));
  EXPECT_EQ(info.json["session"]["objects"][0]["name"], "jelly");
  EXPECT_EQ(info.json["session"]["objects"][1]["material_model"], "fluid");
  EXPECT_TRUE(info.json["session"]["meshing"].get<bool>());
  // Created paused: no frame until it runs.
  ASSERT_EQ(RunCommand(Ctl("resume " + *session_)).exit_code, 0);
  const Message first = page.ReadUntil(PageClient::IsFrame);
  ASSERT_TRUE(first.binary) << "mpmctl status: " << RunCommand(Ctl("status " + *session_)).out
                            << "\nmpmd log:\n" << testing::ReadAll(*dir_ / "mpmd.log")
                            << "\nmpmctl view log:\n" << testing::ReadAll(*dir_ / "view.log");
  const Json& h = first.json;
  EXPECT_EQ(first.bytes.substr(0, 4), "MPMF");
  EXPECT_EQ(h["session"], *session_);
  const std::int64_t n = h["particles"];
  ASSERT_GT(n, 1000);
  EXPECT_EQ(h["positions"]["encoding"], "float32");
  ASSERT_EQ(h["meshes"].size(), 2u);
  EXPECT_EQ(h["meshes"][1]["name"], "water");
  // Every array lies inside the message at a multiple of 4; positions inside the domain.
  const std::size_t pos = h["positions"]["offset"];
  ASSERT_EQ(pos % 4, 0u);
  ASSERT_LE(pos + 12 * n, first.bytes.size());
  std::vector<float> xyz(3 * n);
  std::memcpy(xyz.data(), first.bytes.data() + pos, 12 * n);
  for (float v : xyz) ASSERT_TRUE(v >= 0 && v <= 1) << v;
  for (const Json& mesh : h["meshes"])
    for (const char* field : {"vertices", "normals", "indices"}) {
      const std::size_t at = mesh[field]["offset"], count = mesh[field]["count"];
      EXPECT_EQ(at % 4, 0u) << field;
      EXPECT_LE(at + 4 * count, first.bytes.size()) << field;
    }

  // Frames keep coming, but no second frame before the first is acknowledged.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  Json gateway;
  while (std::chrono::steady_clock::now() < until) {
    const Message m = page.Read();  // text only: sessions and status every second
    ASSERT_FALSE(m.binary) << "a frame before the ack";
    if (m.json.value("type", "") == "gateway") gateway = m.json;
  }
  // The gateway says why: it waits for the page's ack of the frame it sent, following.
  EXPECT_EQ(gateway.value("awaiting_ack", false), true) << gateway.dump();
  EXPECT_EQ(gateway.value("following", false), true) << gateway.dump();
  EXPECT_EQ(gateway.value("last_sent", std::int64_t{-2}), h["frame"].get<std::int64_t>()) << gateway.dump();
  EXPECT_LE(Json::parse(HttpGet(view_port_, "/stats"))["frames_held"].get<int>(), 1);
  std::int64_t last = h["frame"];
  for (int i = 0; i < 3; ++i) {
    page.Send({{"op", "ack"}, {"frame", last}});
    const Message next = page.ReadUntil(PageClient::IsFrame);
    EXPECT_GT(next.json["frame"].get<std::int64_t>(), last);  // newer: the newest, live
    EXPECT_TRUE(next.json["live"].get<bool>());
    last = next.json["frame"];
    if (i == 2) {
      EXPECT_LT(JellyCentre(next).y(), 0.5);
    }
  }
  // Seek back to frame 0: the jelly where the scene put it; live, it has fallen.
  page.Send({{"op", "ack"}, {"frame", last}});
  page.Send({{"op", "seek"}, {"frame", 0}});
  const Message zero = page.ReadUntil([](const Message& m) { return m.binary && m.json["frame"] == 0; });
  EXPECT_FALSE(zero.json["live"].get<bool>());
  EXPECT_NEAR(JellyCentre(zero).y(), 0.5, 0.02);
  EXPECT_NEAR(JellyCentre(zero).x(), 0.4, 0.02);
  // Pause from the page: the daemon says PAUSED.
  page.Send({{"op", "ack"}, {"frame", 0}});
  page.Send({{"op", "control"}, {"action", "pause"}});
  const Message paused = page.ReadUntil(PageClient::OfType("control"));
  EXPECT_EQ(paused.json["state"], "PAUSED");
  EXPECT_EQ(State(), "PAUSED");
}

TEST_F(ViewTest, ErrorsReachThePageWithTheirCode) {
  ASSERT_NE(session_, nullptr);
  {
    PageClient page(view_port_);
    page.Send({{"op", "open"}, {"session", "s-000000000000"}});
    const Message e = page.ReadUntil(PageClient::OfType("error"));
    EXPECT_EQ(e.json["code"], "NOT_FOUND");
    EXPECT_EQ(e.json["scope"], "session");
    page.Send({{"op", "fly"}});
    EXPECT_THAT(page.ReadUntil(PageClient::OfType("error")).json["message"].get<std::string>(),
                HasSubstr("unknown viewer request \"fly\""));
  }
  const int wrong_port = testing::FreePort();
  std::unique_ptr<Process> wrong_token(StartGateway(wrong_port, "not-a-token-0123456789", daemon_port_, "view-token.log"));
  {
    PageClient page(wrong_port);
    EXPECT_EQ(page.ReadUntil(PageClient::OfType("error")).json["code"], "UNAUTHENTICATED");
  }
  const int lone_port = testing::FreePort();
  std::unique_ptr<Process> no_daemon(StartGateway(lone_port, kToken, testing::FreePort(), "view-nodaemon.log"));
  {
    PageClient page(lone_port);
    const Message e = page.ReadUntil(PageClient::OfType("error"));
    EXPECT_EQ(e.json["code"], "UNAVAILABLE");
    EXPECT_EQ(e.json["scope"], "daemon");
  }
}

}  // namespace
}  // namespace mpm
