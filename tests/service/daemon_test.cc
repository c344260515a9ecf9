// The daemon around the service: grpc.health.v1 (SERVING, then NOT_SERVING once shutdown
// begins), server reflection (lists mpm.v1.Simulation and grpc.health.v1.Health, serves the
// proto files), graceful shutdown (open streams end UNAVAILABLE, running and queued sessions
// end CANCELLED "daemon shutting down"; --on-shutdown finish lets them complete), a busy port,
// and the real mpmd binary: SIGTERM exits 0, bad flags and files exit non-zero with one line.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/message.h>
#include <grpcpp/impl/codegen/rpc_method.h>
#include <gtest/gtest.h>

#include "daemon_fixture.h"
#include "grpc/health/v1/health.grpc.pb.h"

extern char** environ;

namespace mpm {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using grpc::health::v1::Health;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;
using test::Client;
using test::MakeScene;
using test::SceneSpec;
namespace fs = std::filesystem;
namespace pb = google::protobuf;

using SteadyClock = std::chrono::steady_clock;

double Seconds(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

grpc::Status HealthCheck(const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
                         HealthCheckResponse* out) {
  auto stub = Health::NewStub(channel);
  HealthCheckRequest r;
  r.set_service(service);
  grpc::ClientContext c;
  c.set_deadline(std::chrono::system_clock::now() + 2s);
  return stub->Check(&c, r, out);
}

// One request on grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo (what 1.51's
// plugin serves). Debian ships no generated reflection header; the messages come from the
// descriptors libgrpc++_reflection registers in protobuf's generated pool.
class Reflection {
 public:
  explicit Reflection(std::shared_ptr<grpc::Channel> channel) : channel_(std::move(channel)) {
    const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
    request_type_ = pool->FindMessageTypeByName("grpc.reflection.v1alpha.ServerReflectionRequest");
    response_type_ = pool->FindMessageTypeByName("grpc.reflection.v1alpha.ServerReflectionResponse");
  }
  bool ok() const { return request_type_ && response_type_; }

  // Sends one request with `field` = `value`; returns the response (null on failure).
  std::unique_ptr<pb::Message> Ask(const std::string& field, const std::string& value) {
    pb::MessageFactory* factory = pb::MessageFactory::generated_factory();
    std::unique_ptr<pb::Message> request(factory->GetPrototype(request_type_)->New());
    request->GetReflection()->SetString(request.get(), request_type_->FindFieldByName(field), value);
    const grpc::internal::RpcMethod method("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                           grpc::internal::RpcMethod::BIDI_STREAMING);
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + 5s);
    std::unique_ptr<grpc::ClientReaderWriter<pb::Message, pb::Message>> stream(
        grpc::internal::ClientReaderWriterFactory<pb::Message, pb::Message>::Create(channel_.get(),
                                                                                   method, &c));
    std::unique_ptr<pb::Message> response(factory->GetPrototype(response_type_)->New());
    const bool ok = stream->Write(*request) && stream->WritesDone() && stream->Read(response.get());
    const grpc::Status st = stream->Finish();
    EXPECT_TRUE(ok && st.ok()) << test::Describe(st);
    if (!ok) return nullptr;
    return response;
  }

  std::vector<std::string> ListServices() {
    std::vector<std::string> names;
    auto response = Ask("list_services", "");
    if (!response) return names;
    const pb::FieldDescriptor* list_field = response_type_->FindFieldByName("list_services_response");
    const pb::Message& list = response->GetReflection()->GetMessage(*response, list_field);
    const pb::FieldDescriptor* service_field = list.GetDescriptor()->FindFieldByName("service");
    for (int i = 0; i < list.GetReflection()->FieldSize(list, service_field); ++i) {
      const pb::Message& s = list.GetReflection()->GetRepeatedMessage(list, service_field, i);
      names.push_back(s.GetReflection()->GetString(s, s.GetDescriptor()->FindFieldByName("name")));
    }
    return names;
  }

  // The file descriptors the server sends for a symbol.
  std::vector<pb::FileDescriptorProto> FilesContaining(const std::string& symbol) {
    std::vector<pb::FileDescriptorProto> files;
    auto response = Ask("file_containing_symbol", symbol);
    if (!response) return files;
    const pb::FieldDescriptor* fd_field = response_type_->FindFieldByName("file_descriptor_response");
    const pb::Message& fd = response->GetReflection()->GetMessage(*response, fd_field);
    const pb::FieldDescriptor* bytes_field = fd.GetDescriptor()->FindFieldByName("file_descriptor_proto");
    for (int i = 0; i < fd.GetReflection()->FieldSize(fd, bytes_field); ++i) {
      pb::FileDescriptorProto file;
      EXPECT_TRUE(file.ParseFromString(fd.GetReflection()->GetRepeatedString(fd, bytes_field, i)));
      files.push_back(file);
    }
    return files;
  }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  const pb::Descriptor* request_type_ = nullptr;
  const pb::Descriptor* response_type_ = nullptr;
};

TEST(DaemonTest, HealthIsServing) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  HealthCheckResponse h;
  ASSERT_TRUE(HealthCheck(client.channel(), "", &h).ok());
  EXPECT_EQ(h.status(), HealthCheckResponse::SERVING);
  const grpc::Status st = HealthCheck(client.channel(), "mpm.v1.Simulation", &h);
  ASSERT_TRUE(st.ok()) << test::Describe(st);
  EXPECT_EQ(h.status(), HealthCheckResponse::SERVING);
  EXPECT_EQ(HealthCheck(client.channel(), "no.such.Service", &h).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(DaemonTest, ReflectionListsServicesAndServesProtoFiles) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  Reflection reflection(client.channel());
  ASSERT_TRUE(reflection.ok()) << "reflection descriptors missing from the generated pool";
  const std::vector<std::string> services = reflection.ListServices();
  EXPECT_THAT(services, Contains("mpm.v1.Simulation"));
  EXPECT_THAT(services, Contains("grpc.health.v1.Health"));
  EXPECT_THAT(services, Contains("grpc.reflection.v1alpha.ServerReflection"));
  const auto files = reflection.FilesContaining("mpm.v1.Simulation");
  ASSERT_FALSE(files.empty());
  bool found = false;
  for (const pb::FileDescriptorProto& f : files) {
    if (f.name() != "mpm/v1/simulation.proto") continue;
    found = true;
    ASSERT_EQ(f.service_size(), 1);
    std::vector<std::string> methods;
    for (const auto& m : f.service(0).method()) methods.push_back(m.name());
    EXPECT_THAT(methods, Contains("StreamFrames"));
    EXPECT_THAT(methods, Contains("CreateSession"));
  }
  EXPECT_TRUE(found);
}

TEST(DaemonTest, ShutdownEndsStreamsAndCancelsSessions) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string running = client.MustCreate(MakeScene(test::Endless()));
  const std::string queued = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(running, 2);
  std::atomic<bool> stream_ended{false};
  grpc::Status stream_status, watch_status;
  v1::SessionEvent last_event;
  std::size_t frames_received = 0;
  std::thread streamer([&] {
    std::vector<test::ReceivedFrame> frames;
    stream_status = client.Stream(test::StreamRequest(running), &frames);
    frames_received = frames.size();
    stream_ended = true;
  });
  std::thread watcher([&] {
    grpc::ClientContext c;
    client.Prepare(&c);
    v1::WatchSessionRequest r;
    r.set_session_id(running);
    auto reader = client.stub()->WatchSession(&c, r);
    v1::SessionEvent e;
    while (reader->Read(&e)) last_event = e;
    watch_status = reader->Finish();
  });
  client.WaitForFrames(running, 4);
  const auto t0 = SteadyClock::now();
  std::thread shutdown([&] { daemon->Shutdown(); });
  while (!stream_ended && Seconds(t0) < 10) std::this_thread::sleep_for(1ms);
  const double stream_seconds = Seconds(t0);
  ASSERT_TRUE(stream_ended) << "the stream stayed open after Shutdown()";
  // Draining began after health went NOT_SERVING: health answers NOT_SERVING or nothing.
  HealthCheckResponse h;
  const grpc::Status health = HealthCheck(client.channel(), "", &h);
  if (health.ok()) {
    EXPECT_EQ(h.status(), HealthCheckResponse::NOT_SERVING);
  }
  shutdown.join();
  watcher.join();
  streamer.join();
  const double shutdown_seconds = Seconds(t0);
  std::printf("[ figures  ] stream ended %.3f s after Shutdown() began; Shutdown() took %.3f s\n",
              stream_seconds, shutdown_seconds);
  EXPECT_LT(shutdown_seconds, 10);
  EXPECT_EQ(stream_status.error_code(), grpc::StatusCode::UNAVAILABLE) << test::Describe(stream_status);
  EXPECT_THAT(stream_status.error_message(), HasSubstr("daemon shutting down"));
  EXPECT_GE(frames_received, 4u);
  // The watch ends UNAVAILABLE, or normally right after telling the session's end.
  if (watch_status.ok()) {
    EXPECT_EQ(last_event.session().state(), v1::CANCELLED);
    EXPECT_EQ(last_event.session().error(), "daemon shutting down");
  } else {
    EXPECT_EQ(watch_status.error_code(), grpc::StatusCode::UNAVAILABLE) << test::Describe(watch_status);
  }
  for (const std::string& id : {running, queued}) {
    SessionInfo info;
    ASSERT_TRUE(daemon->sessions().Get("anonymous", id, &info).ok());
    EXPECT_EQ(info.state, SessionState::kCancelled) << id;
    EXPECT_EQ(info.error, "daemon shutting down") << id;
    EXPECT_NE(info.end_time, Clock::time_point{});
  }
  // Nothing new is accepted.
  v1::Session s;
  EXPECT_FALSE(client.Create(MakeScene(SceneSpec{}), &s).ok());
  daemon->Shutdown();  // idempotent
}

TEST(DaemonTest, ShutdownFinishLetsSessionsComplete) {
  DaemonOptions options = test::TestOptions();
  options.on_shutdown = ShutdownMode::kFinish;
  options.shutdown_timeout = 20s;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  SceneSpec spec = test::Endless();
  spec.frames = 6;
  const std::string a = client.MustCreate(MakeScene(spec));
  const std::string b = client.MustCreate(MakeScene(spec));  // queued behind a
  client.WaitForFrames(a, 1);
  std::vector<test::ReceivedFrame> frames;
  grpc::Status stream_status;
  std::thread streamer([&] { stream_status = client.Stream(test::StreamRequest(b), &frames); });
  std::this_thread::sleep_for(50ms);
  daemon->Shutdown();
  streamer.join();
  for (const std::string& id : {a, b}) {
    SessionInfo info;
    ASSERT_TRUE(daemon->sessions().Get("anonymous", id, &info).ok());
    EXPECT_EQ(info.state, SessionState::kCompleted) << id;
  }
  // The stream followed b to its end (or was cut by the drain right after it).
  if (stream_status.ok())
    EXPECT_EQ(frames.size(), 7u);
  else
    EXPECT_EQ(stream_status.error_code(), grpc::StatusCode::UNAVAILABLE) << test::Describe(stream_status);
}

TEST(DaemonTest, ShutdownFinishCancelsAfterTheTimeout) {
  DaemonOptions options = test::TestOptions();
  options.on_shutdown = ShutdownMode::kFinish;
  options.shutdown_timeout = 200ms;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 1);
  daemon->Shutdown();
  SessionInfo info;
  ASSERT_TRUE(daemon->sessions().Get("anonymous", id, &info).ok());
  EXPECT_EQ(info.state, SessionState::kCancelled);
  EXPECT_EQ(info.error, "daemon shutting down");
}

TEST(DaemonTest, BusyPortIsRefused) {
  auto first = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(first);
  DaemonOptions options = test::TestOptions();
  options.listen = test::Address(first->port());
  std::unique_ptr<Daemon> second;
  const Status s = Daemon::Start(options, &second);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_THAT(s.message(), HasSubstr("--listen: cannot listen on " + options.listen));
  EXPECT_FALSE(second);
  Client client(first->port());
  HealthCheckResponse h;
  EXPECT_TRUE(HealthCheck(client.channel(), "", &h).ok());
}

// ---- the mpmd binary ----

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  ::close(fd);
  return ntohs(a.sin_port);
}

// mpmd run as a child process, its stderr in a file.
class Mpmd {
 public:
  explicit Mpmd(std::vector<std::string> args) {
    stderr_path_ = fs::temp_directory_path() /
                   ("mpmd_test_" + std::to_string(::getpid()) + "_" + std::to_string(count_++) + ".err");
    args.insert(args.begin(), MPMD_PATH);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    EXPECT_EQ(posix_spawn(&pid_, MPMD_PATH, &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Mpmd() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    fs::remove(stderr_path_);
  }
  // Waits up to `timeout` for the exit; its status, or -1 if it is still running.
  int Wait(std::chrono::milliseconds timeout) {
    const auto deadline = SteadyClock::now() + timeout;
    while (SteadyClock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(5ms);
    }
    return -1;
  }
  void Signal(int sig) { ::kill(pid_, sig); }
  std::string Stderr() const {
    std::ifstream in(stderr_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  fs::path stderr_path_;
  static inline int count_ = 0;
};

TEST(MpmdTest, SigtermExitsZeroAndEndsStreams) {
  const int port = FreePort();
  Mpmd mpmd({"--listen", test::Address(port), "--threads", "1", "--log-level", "info"});
  // Listening within a few seconds (connecting earlier would only meet gRPC's reconnect
  // back-off).
  const auto t0 = SteadyClock::now();
  while (Seconds(t0) < 10 && mpmd.Stderr().find("listening on") == std::string::npos)
    std::this_thread::sleep_for(5ms);
  ASSERT_THAT(mpmd.Stderr(), HasSubstr("mpmd listening on " + test::Address(port)));
  std::printf("[ figures  ] mpmd listening %.3f s after its start\n", Seconds(t0));
  Client client(port);
  HealthCheckResponse h;
  ASSERT_TRUE(HealthCheck(client.channel(), "", &h).ok());
  ASSERT_EQ(h.status(), HealthCheckResponse::SERVING) << mpmd.Stderr();
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 1);
  grpc::Status stream_status;
  std::thread streamer([&] { stream_status = client.Stream(test::StreamRequest(id), nullptr); });
  client.WaitForFrames(id, 2);
  const auto t1 = SteadyClock::now();
  mpmd.Signal(SIGTERM);
  const int code = mpmd.Wait(10s);
  const double seconds = Seconds(t1);
  streamer.join();
  std::printf("[ figures  ] mpmd exited %.3f s after SIGTERM\n", seconds);
  EXPECT_EQ(code, 0) << mpmd.Stderr();
  EXPECT_LT(seconds, 5);
  EXPECT_EQ(stream_status.error_code(), grpc::StatusCode::UNAVAILABLE) << test::Describe(stream_status);
  const std::string log = mpmd.Stderr();
  EXPECT_THAT(log, HasSubstr("mpmd: received SIGTERM"));
  EXPECT_THAT(log, HasSubstr("CANCELLED"));
  EXPECT_THAT(log, HasSubstr("mpmd stopped"));
}

TEST(MpmdTest, BadFlagsAndFilesExitNonZeroWithOneLine) {
  const fs::path dir = fs::temp_directory_path() / ("mpmd_flags_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "short_tokens") << "short alice\n";
  // A busy port.
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--max-running", "0"}, "--max-running"},
      {{"--auth-tokens", (dir / "none").string()}, "--auth-tokens"},
      {{"--auth-tokens", dir.string()}, "--auth-tokens"},  // a folder
      {{"--auth-tokens", (dir / "short_tokens").string()}, "short_tokens:1: token shorter than 16"},
      {{"--tls-cert", (dir / "short_tokens").string()}, "--tls-cert and --tls-key"},
      {{"--no-such-flag"}, "--no-such-flag"},
      {{"--node-id", "Node_1"}, "--node-id: \"Node_1\" is not a node id"},
      {{"--node-id", std::string(33, 'n')}, "--node-id"},
      {{"--peers", "n2=127.0.0.1:1,n3"}, "--peers: \"n3\" is not node=host:port"},
      {{"--listen", test::Address(daemon->port())}, "--listen: cannot listen"},
  };
  for (const auto& [args, text] : cases) {
    std::vector<std::string> all = args;
    all.insert(all.end(), {"--log-level", "error"});
    if (args[0] != "--listen") all.insert(all.end(), {"--listen", "127.0.0.1:0"});
    Mpmd mpmd(all);
    const int code = mpmd.Wait(10s);
    const std::string err = mpmd.Stderr();
    EXPECT_GT(code, 0) << args[0] << ": " << err;
    EXPECT_NE(code, 128 + SIGSEGV) << args[0] << " crashed";
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args[0] << ": " << err;
    EXPECT_THAT(err, HasSubstr(text)) << args[0];
    EXPECT_THAT(err, ::testing::StartsWith("mpmd: ")) << args[0];
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mpm
