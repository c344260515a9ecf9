// FrameStore: publish / get / range, eviction oldest-published first across sessions within
// the byte budget, OUT_OF_RANGE messages naming the oldest frame held, Remove, and readers
// keeping an evicted frame alive.
#include "session/frame_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using ::testing::HasSubstr;

// A frame of `particles` particles (positions only) and its Bytes().
std::shared_ptr<const Frame> MakeFrame(std::int64_t index, std::size_t particles = 100) {
  auto f = std::make_shared<Frame>();
  f->index = index;
  f->time = index / 120.0;
  f->positions.assign(3 * particles, float(index));
  return f;
}

const std::size_t kFrameBytes = MakeFrame(0)->Bytes();

TEST(FrameStoreTest, FrameBytesCountArraysAndMeshes) {
  Frame f;
  f.positions.resize(30);
  f.velocities.resize(30);
  f.material.resize(10);
  f.object.resize(10);
  f.meshes.resize(1);
  f.meshes[0].vertices.resize(4);
  f.meshes[0].normals.resize(4);
  f.meshes[0].triangles.resize(2);
  EXPECT_EQ(f.Bytes(), sizeof(Frame) + 60 * 4 + 20 * 2 + sizeof(SurfaceMesh) + 8 * 12 + 2 * 12);
  EXPECT_EQ(f.particle_count(), 10);
}

TEST(FrameStoreTest, PutGetRange) {
  FrameStore store(1 << 20);
  std::int64_t oldest, newest;
  store.Range("a", &oldest, &newest);
  EXPECT_EQ(oldest, -1);
  EXPECT_EQ(newest, -1);
  for (int i = 0; i < 3; ++i) store.Put("a", MakeFrame(i));
  store.Range("a", &oldest, &newest);
  EXPECT_EQ(oldest, 0);
  EXPECT_EQ(newest, 2);
  std::shared_ptr<const Frame> f;
  ASSERT_TRUE(store.Get("a", 1, &f).ok());
  EXPECT_EQ(f->index, 1);
  EXPECT_EQ(f->positions[0], 1.0f);
  EXPECT_EQ(store.bytes_used(), 3 * kFrameBytes);
  EXPECT_EQ(store.evictions(), 0);

  const Status future = store.Get("a", 5, &f);
  EXPECT_EQ(future.code(), StatusCode::kOutOfRange);
  EXPECT_THAT(future.message(), HasSubstr("frame 5 is not produced yet"));
  EXPECT_EQ(store.Get("b", 0, &f).code(), StatusCode::kOutOfRange);
}

TEST(FrameStoreTest, EvictsOldestWithinBudgetAndNamesOldestHeld) {
  const std::size_t budget = 4 * kFrameBytes + kFrameBytes / 2;  // room for 4 frames
  FrameStore store(budget);
  for (int i = 0; i < 10; ++i) {
    store.Put("a", MakeFrame(i));
    EXPECT_LE(store.bytes_used(), budget) << "after frame " << i;
  }
  std::int64_t oldest, newest;
  store.Range("a", &oldest, &newest);
  EXPECT_EQ(oldest, 6);
  EXPECT_EQ(newest, 9);
  EXPECT_EQ(store.evictions(), 6);
  EXPECT_EQ(store.bytes_used(), 4 * kFrameBytes);
  std::shared_ptr<const Frame> f;
  const Status s = store.Get("a", 2, &f);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_THAT(s.message(), HasSubstr("frame 2 is no longer held; the oldest frame held is 6"));
  EXPECT_TRUE(store.Get("a", 6, &f).ok());
}

TEST(FrameStoreTest, EvictionIsOldestPublishedFirstAcrossSessions) {
  FrameStore store(4 * kFrameBytes);
  store.Put("a", MakeFrame(0));
  store.Put("b", MakeFrame(0));
  store.Put("a", MakeFrame(1));
  store.Put("b", MakeFrame(1));
  store.Put("b", MakeFrame(2));  // evicts a/0
  std::int64_t oldest, newest;
  store.Range("a", &oldest, &newest);
  EXPECT_EQ(oldest, 1);
  store.Range("b", &oldest, &newest);
  EXPECT_EQ(oldest, 0);
  store.Put("b", MakeFrame(3));  // evicts b/0
  store.Range("b", &oldest, &newest);
  EXPECT_EQ(oldest, 1);
  EXPECT_EQ(newest, 3);
  EXPECT_EQ(store.bytes_used(), 4 * kFrameBytes);
}

TEST(FrameStoreTest, RemoveFreesAndSkipsStaleOrder) {
  FrameStore store(3 * kFrameBytes);
  store.Put("a", MakeFrame(0));
  store.Put("a", MakeFrame(1));
  store.Put("b", MakeFrame(0));
  store.Remove("a");
  EXPECT_EQ(store.bytes_used(), kFrameBytes);
  std::shared_ptr<const Frame> f;
  const Status s = store.Get("a", 0, &f);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  // a's frames are gone: publishing b's frames evicts nothing until the budget is reached.
  store.Put("b", MakeFrame(1));
  store.Put("b", MakeFrame(2));
  EXPECT_EQ(store.evictions(), 0);
  store.Put("b", MakeFrame(3));
  EXPECT_EQ(store.evictions(), 1);
  EXPECT_EQ(store.bytes_used(), 3 * kFrameBytes);
  store.Remove("nobody");
  store.Remove("b");
  EXPECT_EQ(store.bytes_used(), 0u);
}

TEST(FrameStoreTest, ReaderKeepsEvictedFrameAlive) {
  FrameStore store(kFrameBytes);
  store.Put("a", MakeFrame(0));
  std::shared_ptr<const Frame> held;
  ASSERT_TRUE(store.Get("a", 0, &held).ok());
  store.Put("a", MakeFrame(1));
  EXPECT_EQ(store.evictions(), 1);
  EXPECT_EQ(held->index, 0);
  EXPECT_EQ(held->positions.size(), 300u);
  EXPECT_EQ(held.use_count(), 1);  // the store no longer holds it
}

}  // namespace
}  // namespace mpm
