// Flow between the engine and subscribers through a real daemon: a slow (here: stalled)
// subscriber neither holds the simulation back nor pushes the FrameStore over its budget; a
// frame the budget evicted answers OUT_OF_RANGE naming the oldest frame still held; a client
// that disconnects mid-stream frees its handler (the session can be deleted, the daemon keeps
// serving).
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <regex>
#include <thread>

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
using test::ReceivedFrame;
using test::SceneSpec;

double WallSeconds(const v1::Session& s) {
  return (TimeUtil::TimestampToNanoseconds(s.end_time()) -
          TimeUtil::TimestampToNanoseconds(s.start_time())) * 1e-9;
}

// Samples the store's bytes in the background; max() is the most it saw.
class MemorySampler {
 public:
  explicit MemorySampler(const FrameStore& store)
      : store_(store), thread_([this] {
          while (!stop_) {
            max_ = std::max(max_.load(), store_.bytes_used());
            ++samples_;
            std::this_thread::sleep_for(200us);
          }
        }) {}
  ~MemorySampler() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::size_t max() const { return max_; }
  int samples() const { return samples_; }

 private:
  const FrameStore& store_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> max_{0};
  std::atomic<int> samples_{0};
  std::thread thread_;
};

// A gate the subscriber's callback waits at until the test opens it.
class Gate {
 public:
  void Wait() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return open_; });
  }
  void Open() {
    std::lock_guard lock(mu_);
    open_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = false;
};

SceneSpec FortyFrames() {
  SceneSpec spec;
  spec.frames = 40;
  spec.boxes[0].size = 0.2;  // 10^3 particles: ~12 KB a frame
  return spec;
}

TEST(FlowTest, StalledSubscriberDoesNotHoldTheSessionBack) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  // Alone first, for the figures.
  const std::string alone = client.MustCreate(MakeScene(FortyFrames()));
  const v1::Session a = client.WaitFinished(alone);
  ASSERT_EQ(a.state(), v1::COMPLETED);

  const std::string id = client.MustCreate(MakeScene(FortyFrames()), /*start_paused=*/true);
  Client slow(test::SlowReaderChannel(daemon->port()));
  Gate gate;
  std::atomic<int> received{0};
  std::vector<ReceivedFrame> frames;
  grpc::Status status;
  std::thread reader([&] {
    status = slow.Stream(test::StreamRequest(id), &frames, [&](const ReceivedFrame&) {
      if (received++ == 0) gate.Wait();  // stalls after its first frame
    });
  });
  v1::Session s;
  ASSERT_TRUE(client.Resume(id, &s).ok());
  // The session completes while its only subscriber is stuck at frame 0.
  const v1::Session done = client.WaitFinished(id);
  EXPECT_EQ(done.state(), v1::COMPLETED);
  EXPECT_EQ(received.load(), 1);
  gate.Open();
  reader.join();
  ASSERT_TRUE(status.ok()) << test::Describe(status);
  EXPECT_EQ(frames.size(), 41u);  // the budget (256 MiB) kept every frame
  std::printf("[ figures  ] 40 frames alone %.3f s, with a stalled subscriber %.3f s\n",
              WallSeconds(a), WallSeconds(done));
}

TEST(FlowTest, StalledSubscriberCannotPushMemoryOverTheBudget) {
  // Room for about 8 frames of ~12 KB.
  DaemonOptions options = test::TestOptions();
  options.frame_memory = 100 << 10;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(FortyFrames()), /*start_paused=*/true);
  MemorySampler sampler(daemon->frame_store());
  Client slow(test::SlowReaderChannel(daemon->port()));
  Gate gate;
  std::atomic<int> received{0};
  std::vector<ReceivedFrame> frames;
  grpc::Status status;
  std::thread reader([&] {
    status = slow.Stream(test::StreamRequest(id), &frames, [&](const ReceivedFrame&) {
      EXPECT_LE(daemon->frame_store().bytes_used(), options.frame_memory);
      if (received++ == 0) gate.Wait();
    });
  });
  // Resume only once the stream's handler is in (waiting for frame 0 of the paused session):
  // resumed earlier, the session could evict frame 0 before a new channel's call arrived.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (daemon->active_calls() < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_GE(daemon->active_calls(), 1) << "the stream never reached the daemon";
  v1::Session s;
  ASSERT_TRUE(client.Resume(id, &s).ok());
  const v1::Session done = client.WaitFinished(id);
  EXPECT_EQ(done.state(), v1::COMPLETED);
  EXPECT_EQ(done.newest_frame(), 40);
  EXPECT_GT(done.oldest_frame(), 20);  // most frames were evicted
  EXPECT_GT(daemon->frame_store().evictions(), 20);
  gate.Open();
  reader.join();
  sampler.Stop();
  EXPECT_GT(sampler.samples(), 10);
  EXPECT_LE(sampler.max(), options.frame_memory);
  EXPECT_GT(sampler.max(), options.frame_memory / 2);
  // The subscriber got a run of frames from 0 (those in flight when it stalled), then the
  // first one the budget had evicted answered OUT_OF_RANGE naming the oldest still held then:
  // past the missing frame and, since eviction only moves forward, at most the oldest held at
  // the end. Usually the run is a few frames and the refusal comes once the session is done
  // (the oldest named is the last one); on a busy machine the stream may ask earlier, even
  // for frame 0 (its handler woke only after 8 more frames had evicted it), and the
  // answer is the same in kind.
  EXPECT_EQ(status.error_code(), grpc::StatusCode::OUT_OF_RANGE) << test::Describe(status);
  for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frames[k].header.index(), std::int64_t(k));
  std::smatch named;
  const std::string message = status.error_message();
  ASSERT_TRUE(std::regex_search(message, named,
                                std::regex("frame ([0-9]+) is no longer held; the oldest frame held is ([0-9]+)")))
      << message;
  EXPECT_EQ(std::stoll(named[1]), std::int64_t(frames.size()));
  EXPECT_GT(std::stoll(named[2]), std::int64_t(frames.size()));
  EXPECT_LE(std::stoll(named[2]), done.oldest_frame());
  // Asking again from the oldest frame held gets the rest.
  std::vector<ReceivedFrame> rest;
  ASSERT_TRUE(client.Stream(test::StreamRequest(id, done.oldest_frame()), &rest).ok());
  EXPECT_EQ(rest.size(), std::size_t(41 - done.oldest_frame()));
  v1::GetFrameRequest r;
  r.set_session_id(id);
  r.set_frame(0);
  v1::GetFrameResponse got;
  const grpc::Status evicted = client.GetFrame(r, &got);
  EXPECT_EQ(evicted.error_code(), grpc::StatusCode::OUT_OF_RANGE);
  EXPECT_THAT(evicted.error_message(),
              HasSubstr("the oldest frame held is " + std::to_string(done.oldest_frame())));
}

TEST(FlowTest, EvictionIsAcrossSessionsWithinOneBudget) {
  DaemonOptions options = test::TestOptions();
  options.frame_memory = 200 << 10;
  auto daemon = test::StartDaemon(options);
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  MemorySampler sampler(daemon->frame_store());
  const std::string first = client.MustCreate(MakeScene(FortyFrames()));
  EXPECT_GT(client.WaitFinished(first).oldest_frame(), 20);  // ~16 frames fit
  const std::string second = client.MustCreate(MakeScene(FortyFrames()));
  client.WaitFinished(second);
  const v1::Session f = client.MustGet(first);
  EXPECT_EQ(f.oldest_frame(), -1);  // the second session's newer frames evicted all of them
  EXPECT_EQ(f.newest_frame(), -1);
  v1::GetFrameRequest r;
  r.set_session_id(first);
  r.set_frame(40);
  v1::GetFrameResponse got;
  const grpc::Status st = client.GetFrame(r, &got);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::OUT_OF_RANGE);
  EXPECT_THAT(st.error_message(), HasSubstr("no frames of this session are held"));
  sampler.Stop();
  EXPECT_LE(sampler.max(), options.frame_memory);
}

TEST(FlowTest, DisconnectMidStreamFreesTheHandler) {
  auto daemon = test::StartDaemon(test::TestOptions());
  ASSERT_TRUE(daemon);
  Client client(daemon->port());
  const std::string id = client.MustCreate(MakeScene(test::Endless()));
  client.WaitForFrames(id, 2);
  // Several clients: one stops reading after two frames and cancels; one waits for a live
  // frame of the session paused under it and cancels.
  for (int round = 0; round < 4; ++round) {
    grpc::ClientContext context;
    client.Prepare(&context);
    auto reader = client.stub()->StreamFrames(&context, test::StreamRequest(id));
    v1::FrameChunk chunk;
    int ends = 0;
    while (ends < 2 && reader->Read(&chunk)) ends += chunk.has_end();
    EXPECT_EQ(ends, 2);
    context.TryCancel();
    while (reader->Read(&chunk)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  v1::Session s;
  ASSERT_TRUE(client.Pause(id, &s).ok());
  {
    grpc::ClientContext context;
    client.Prepare(&context);
    auto reader = client.stub()->StreamFrames(&context, test::StreamRequest(id, s.progress().frames_done() + 1));
    std::this_thread::sleep_for(100ms);  // the handler now waits for a frame that does not come
    context.TryCancel();
    v1::FrameChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  ASSERT_TRUE(client.Delete(id).ok());
  EXPECT_EQ(daemon->frame_store().bytes_used(), 0u);
  // Still serving.
  const std::string next = client.MustCreate(MakeScene(SceneSpec{}));
  EXPECT_EQ(client.WaitFinished(next).state(), v1::COMPLETED);
  std::vector<ReceivedFrame> frames;
  ASSERT_TRUE(client.Stream(test::StreamRequest(next), &frames).ok());
  EXPECT_EQ(frames.size(), 9u);
  // A shutdown does not wait for the abandoned handlers (they all returned).
  const auto t0 = std::chrono::steady_clock::now();
  daemon->Shutdown();
  std::printf("[ figures  ] shutdown after the disconnects took %.3f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace
}  // namespace mpm
