// Helpers for the service tests: a real mpm::Daemon on loopback (port 0), real generated stubs
// over a real channel (plaintext, TLS, with or without a bearer token), and a reader of
// StreamFrames that checks the chunk protocol of simulation.proto on every frame: header, data
// chunks of at most 1 MiB, end of the same index; sections that tile [0, total_bytes); the
// sizes and the CRC-32 through the wire's assembler, which decodes each frame
// (wire/frame_proto.h), and the CRC-32 again with zlib, independently of the server's code.
#pragma once

#include <zlib.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "base/log.h"
#include "mpm/v1/simulation.grpc.pb.h"
#include "service/daemon.h"
#include "support/test_scenes.h"
#include "wire/frame_codec.h"
#include "wire/frame_proto.h"

namespace mpm::test {

constexpr std::size_t kMaxChunkBytes = std::size_t(1) << 20;

// Options of a test daemon: loopback port 0, one engine thread, quiet logs.
inline DaemonOptions TestOptions() {
  DaemonOptions o;
  o.listen = "127.0.0.1:0";
  o.frame_memory = std::size_t(256) << 20;
  o.sessions.threads = 1;
  o.sessions.max_running = 1;
  // A refused scene is CreateSession's answer even on a loaded machine (or a sanitizer build);
  // building_test sets 0 to test the other path.
  o.service.admission_wait = std::chrono::seconds(20);
  SetLogLevel(LogLevel::kError);
  return o;
}

inline std::unique_ptr<Daemon> StartDaemon(const DaemonOptions& options) {
  std::unique_ptr<Daemon> daemon;
  const Status s = Daemon::Start(options, &daemon);
  EXPECT_TRUE(s.ok()) << s.ToString();
  if (s.ok()) {
    EXPECT_GT(daemon->port(), 0);
  }
  return daemon;
}

inline std::string Address(int port) { return "127.0.0.1:" + std::to_string(port); }

inline std::shared_ptr<grpc::Channel> MakeChannel(
    const std::string& target, std::shared_ptr<grpc::ChannelCredentials> creds = nullptr) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  return grpc::CreateCustomChannel(target, creds ? creds : grpc::InsecureChannelCredentials(), args);
}

// A channel that buffers little: no BDP probing, a 64 KiB stream window. A client that stops
// reading then stops the server's writes after a few small frames (a slow link), instead of
// letting the transport soak up megabytes.
inline std::shared_ptr<grpc::Channel> SlowReaderChannel(int port) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 64 << 10);
  return grpc::CreateCustomChannel(Address(port), grpc::InsecureChannelCredentials(), args);
}

// Deadline and token of one call.
inline void Prepare(grpc::ClientContext* context, const std::string& token,
                    std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
  context->set_deadline(std::chrono::system_clock::now() + timeout);
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
}

inline std::size_t DTypeBytes(v1::Section::DType t) { return t == v1::Section::UINT16 ? 2 : 4; }

// One frame as StreamFrames or GetFrame delivered it, and decoded (wire/frame_codec.h).
struct ReceivedFrame {
  v1::FrameHeader header;
  std::string data;
  std::uint32_t crc32 = 0;
  Frame frame;  // positions, attributes and meshes as the header's sections hold them

  const v1::Section* Find(v1::Section::Kind kind, int object = -1) const {
    for (const v1::Section& s : header.sections())
      if (s.kind() == kind && s.object() == object) return &s;
    return nullptr;
  }
};

// A GetFrame answer decoded.
inline ReceivedFrame Received(const v1::GetFrameResponse& response) {
  ReceivedFrame f{response.header(), response.data(), response.crc32(), {}};
  FrameHeader header;
  FromProto(f.header, &header);
  const Status s = DecodeFrame(header, f.data, &f.frame);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return f;
}

inline std::uint32_t ZlibCrc32(const std::string& bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::size_t off = 0; off < bytes.size(); off += 1u << 30) {
    const std::size_t n = std::min<std::size_t>(1u << 30, bytes.size() - off);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + off), static_cast<uInt>(n));
  }
  return static_cast<std::uint32_t>(crc);
}

// Checks a header's sections: they tile [0, total_bytes) in order, each length is count x
// components x dtype size.
inline void CheckSections(const v1::FrameHeader& h) {
  std::uint64_t offset = 0;
  for (const v1::Section& s : h.sections()) {
    EXPECT_EQ(s.offset(), offset) << "frame " << h.index() << " section " << s.kind();
    EXPECT_EQ(s.length(), s.count() * s.components() * DTypeBytes(s.dtype()))
        << "frame " << h.index() << " section " << s.kind();
    offset = s.offset() + s.length();
  }
  EXPECT_EQ(offset, h.total_bytes()) << "frame " << h.index();
}

// Reads every frame of a StreamFrames reader, checking the protocol; `on_frame` (optional)
// runs after each complete frame (tests sleep or sample there). Frames are appended to
// `frames` unless it is null. Returns the stream's final status. The wire's assembler checks
// the order of header, data and end, the sizes and the CRC-32, and decodes each frame.
inline grpc::Status ReadFrames(grpc::ClientReader<v1::FrameChunk>* reader,
                               std::vector<ReceivedFrame>* frames,
                               const std::function<void(const ReceivedFrame&)>& on_frame = {}) {
  v1::FrameChunk chunk;
  FrameAssembler assembler;
  ReceivedFrame current;
  while (reader->Read(&chunk)) {
    if (chunk.has_header()) {
      current = ReceivedFrame{};
      current.header = chunk.header();
      CheckSections(current.header);
    } else if (chunk.has_data()) {
      EXPECT_LE(chunk.data().size(), kMaxChunkBytes);
      EXPECT_GT(chunk.data().size(), 0u);
    } else if (chunk.has_end()) {
      EXPECT_EQ(chunk.end().index(), current.header.index());
    }
    bool done = false;
    const Status s = AddChunk(chunk, &assembler, &current.frame, &done);
    EXPECT_TRUE(s.ok()) << s.ToString();
    if (!done) continue;
    current.data = assembler.data();
    current.crc32 = chunk.end().crc32();
    EXPECT_EQ(ZlibCrc32(current.data), current.crc32) << "frame " << current.header.index();
    if (on_frame) on_frame(current);
    if (frames) frames->push_back(std::move(current));
  }
  grpc::Status status = reader->Finish();
  if (status.ok()) {
    EXPECT_FALSE(assembler.in_frame()) << "stream ended inside a frame";
  }
  return status;
}

inline std::vector<std::int64_t> Indices(const std::vector<ReceivedFrame>& frames) {
  std::vector<std::int64_t> out;
  for (const ReceivedFrame& f : frames) out.push_back(f.header.index());
  return out;
}

// A client of the daemon: one channel, one stub, an optional token on every call.
class Client {
 public:
  explicit Client(int port, std::string token = "",
                  std::shared_ptr<grpc::ChannelCredentials> creds = nullptr,
                  const std::string& host = "127.0.0.1")
      : token_(std::move(token)),
        channel_(MakeChannel(host + ":" + std::to_string(port), std::move(creds))),
        stub_(v1::Simulation::NewStub(channel_)) {}

  // A client over a channel the test made (e.g. with its own channel arguments).
  explicit Client(std::shared_ptr<grpc::Channel> channel, std::string token = "")
      : token_(std::move(token)), channel_(std::move(channel)), stub_(v1::Simulation::NewStub(channel_)) {}

  v1::Simulation::Stub* stub() { return stub_.get(); }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  void Prepare(grpc::ClientContext* c,
               std::chrono::milliseconds timeout = std::chrono::seconds(30)) const {
    test::Prepare(c, token_, timeout);
  }

  grpc::Status Create(const v1::Scene& scene, v1::Session* out, bool start_paused = false,
                      const std::map<std::string, std::string>& labels = {}) {
    v1::CreateSessionRequest r;
    *r.mutable_scene() = scene;
    r.set_start_paused(start_paused);
    for (const auto& [k, v] : labels) (*r.mutable_labels())[k] = v;
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->CreateSession(&c, r, out);
  }
  // Creates a session, failing the test if that fails; returns its id.
  std::string MustCreate(const v1::Scene& scene, bool start_paused = false,
                         const std::map<std::string, std::string>& labels = {}) {
    v1::Session s;
    const grpc::Status st = Create(scene, &s, start_paused, labels);
    EXPECT_TRUE(st.ok()) << st.error_code() << ": " << st.error_message();
    return s.id();
  }
  grpc::Status Get(const std::string& id, v1::Session* out) {
    v1::GetSessionRequest r;
    r.set_session_id(id);
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->GetSession(&c, r, out);
  }
  v1::Session MustGet(const std::string& id) {
    v1::Session s;
    const grpc::Status st = Get(id, &s);
    EXPECT_TRUE(st.ok()) << st.error_code() << ": " << st.error_message();
    return s;
  }
  using Unary = grpc::Status (v1::Simulation::Stub::*)(grpc::ClientContext*, const v1::SessionRequest&,
                                                       v1::Session*);
  grpc::Status Call(Unary method, const std::string& id, v1::Session* out) {
    v1::SessionRequest r;
    r.set_session_id(id);
    grpc::ClientContext c;
    Prepare(&c);
    return (stub_.get()->*method)(&c, r, out);
  }
  grpc::Status Pause(const std::string& id, v1::Session* out) {
    return Call(&v1::Simulation::Stub::PauseSession, id, out);
  }
  grpc::Status Resume(const std::string& id, v1::Session* out) {
    return Call(&v1::Simulation::Stub::ResumeSession, id, out);
  }
  grpc::Status Cancel(const std::string& id, v1::Session* out) {
    return Call(&v1::Simulation::Stub::CancelSession, id, out);
  }
  grpc::Status Delete(const std::string& id) {
    v1::SessionRequest r;
    r.set_session_id(id);
    v1::DeleteSessionResponse out;
    grpc::ClientContext c;
    Prepare(&c);
    grpc::Status s = stub_->DeleteSession(&c, r, &out);
    if (s.ok()) {
      EXPECT_EQ(out.session_id(), id);
    }
    return s;
  }
  grpc::Status List(const v1::ListSessionsRequest& r, v1::ListSessionsResponse* out) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->ListSessions(&c, r, out);
  }
  // Opens WatchSession on `id`; `context` (prepared here) must outlive the reader.
  std::unique_ptr<grpc::ClientReader<v1::SessionEvent>> Watch(const std::string& id,
                                                              grpc::ClientContext* context) {
    Prepare(context);
    v1::WatchSessionRequest r;
    r.set_session_id(id);
    return stub_->WatchSession(context, r);
  }
  grpc::Status GetFrame(const v1::GetFrameRequest& r, v1::GetFrameResponse* out) {
    grpc::ClientContext c;
    Prepare(&c);
    return stub_->GetFrame(&c, r, out);
  }

  // Polls GetSession every 5 ms until `done(session)` or `timeout` (generous: the sanitizer
  // trees run 3 to 20 times slower); returns the last answer.
  v1::Session WaitFor(const std::string& id, const std::function<bool(const v1::Session&)>& done,
                      std::chrono::milliseconds timeout = std::chrono::seconds(120)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    v1::Session s;
    while (true) {
      const grpc::Status st = Get(id, &s);
      if (!st.ok()) {
        ADD_FAILURE() << "GetSession " << id << ": " << st.error_message();
        return s;
      }
      if (done(s)) return s;
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "timed out waiting for session " << id << " (state "
                      << v1::SessionState_Name(s.state()) << ", frames "
                      << s.progress().frames_done() << ")";
        return s;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  v1::Session WaitForState(const std::string& id, v1::SessionState state,
                           std::chrono::milliseconds timeout = std::chrono::seconds(120)) {
    return WaitFor(id, [&](const v1::Session& s) { return s.state() == state; }, timeout);
  }
  v1::Session WaitFinished(const std::string& id,
                           std::chrono::milliseconds timeout = std::chrono::seconds(120)) {
    return WaitFor(id, [](const v1::Session& s) {
      return s.state() == v1::COMPLETED || s.state() == v1::FAILED || s.state() == v1::CANCELLED;
    }, timeout);
  }
  // Until the scene is built (the session has left QUEUED and BUILDING with its particles) or
  // the session has finished.
  v1::Session WaitBuilt(const std::string& id,
                        std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    return WaitFor(id, [](const v1::Session& s) {
      return s.particle_count() > 0 || s.state() == v1::COMPLETED || s.state() == v1::FAILED ||
             s.state() == v1::CANCELLED;
    }, timeout);
  }
  v1::Session WaitForFrames(const std::string& id, std::int64_t frames_done,
                            std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    return WaitFor(id, [&](const v1::Session& s) { return s.progress().frames_done() >= frames_done; },
                   timeout);
  }

  // Streams frames, checking the protocol (ReadFrames). `context` lets the caller cancel.
  grpc::Status Stream(const v1::StreamFramesRequest& r, std::vector<ReceivedFrame>* frames,
                      const std::function<void(const ReceivedFrame&)>& on_frame = {},
                      grpc::ClientContext* context = nullptr) {
    grpc::ClientContext local;
    if (!context) {
      context = &local;
      Prepare(context, std::chrono::seconds(60));
    }
    std::unique_ptr<grpc::ClientReader<v1::FrameChunk>> reader = stub_->StreamFrames(context, r);
    return ReadFrames(reader.get(), frames, on_frame);
  }

 private:
  std::string token_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulation::Stub> stub_;
};

inline v1::StreamFramesRequest StreamRequest(const std::string& id, std::int64_t from = 0,
                                             std::int64_t to = -1, std::int64_t stride = 0) {
  v1::StreamFramesRequest r;
  r.set_session_id(id);
  r.set_from_frame(from);
  if (to >= 0) r.set_to_frame(to);
  r.set_stride(stride);
  return r;
}

// "CODE: message" of a status, for failure messages.
inline std::string Describe(const grpc::Status& s) {
  return std::to_string(s.error_code()) + ": " + s.error_message();
}

}  // namespace mpm::test

// Expects a grpc::Status with `code` (a grpc::StatusCode name) and a message containing `text`.
#define EXPECT_CODE(status, code, text)                                                    \
  do {                                                                                     \
    const grpc::Status s_ = (status);                                                      \
    EXPECT_EQ(s_.error_code(), grpc::StatusCode::code) << ::mpm::test::Describe(s_);       \
    EXPECT_THAT(s_.error_message(), ::testing::HasSubstr(text));                           \
  } while (0)
