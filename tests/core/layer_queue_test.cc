#include "core/layer_queue.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace mpm {
namespace {

std::vector<int> Drain(LayerQueue* q, int t) {
  std::vector<int> got;
  for (int x; (x = q->Next(t)) != LayerQueue::kNone;) got.push_back(x);
  return got;
}

TEST(LayerQueueTest, OneThreadTakesEveryItemInOrder) {
  LayerQueue q;
  q.Reset({-1, 1, 3, 5}, {1, 10, 0, 7}, 1);
  EXPECT_EQ(Drain(&q, 0), (std::vector<int>{-1, 1, 3, 5}));
}

TEST(LayerQueueTest, RunsSplitAtTheQuantilesOfTheWork) {
  // Work 1, 1, 1, 1, 8, 1, 1: the midpoints of the items' shares of the total 14 are 0.5,
  // 1.5, 2.5, 3.5, 8, 12.5, 13.5, so 2 threads get items 0-3 (below 7) and 4-6.
  LayerQueue q;
  q.Reset({0, 2, 4, 6, 8, 10, 12}, {1, 1, 1, 1, 8, 1, 1}, 2);
  // Thread 0 takes its run left to right first.
  EXPECT_EQ(q.Next(0), 0);
  EXPECT_EQ(q.Next(0), 2);
  EXPECT_EQ(q.Next(0), 4);
  EXPECT_EQ(q.Next(0), 6);
  // Its run is done: it takes the rightmost item of thread 1's run.
  EXPECT_EQ(q.Next(0), 12);
  EXPECT_EQ(q.Next(1), 8);
  EXPECT_EQ(q.Next(1), 10);
  EXPECT_EQ(q.Next(1), LayerQueue::kNone);
  EXPECT_EQ(q.Next(0), LayerQueue::kNone);
}

TEST(LayerQueueTest, StealsFromTheRunWithTheMostItemsLeft) {
  LayerQueue q;
  // Equal work, 3 threads: runs {0, 1}, {2, 3}, {4, 5}.
  q.Reset({0, 1, 2, 3, 4, 5}, {1, 1, 1, 1, 1, 1}, 3);
  EXPECT_EQ(q.Next(1), 2);  // run 1 now has one item left
  EXPECT_EQ(q.Next(0), 0);
  EXPECT_EQ(q.Next(0), 1);
  EXPECT_EQ(q.Next(0), 5);  // run 2 has two left, more than run 1
  EXPECT_EQ(q.Next(0), 3);  // runs 1 and 2 have one each: the first such run
  EXPECT_EQ(q.Next(0), 4);
  EXPECT_EQ(q.Next(2), LayerQueue::kNone);
}

TEST(LayerQueueTest, MoreThreadsThanItemsAndNoWork) {
  LayerQueue q;
  q.Reset({7, 9}, {0, 0}, 4);
  std::vector<int> got;
  for (int t = 0; t < 4; ++t)
    for (int x : Drain(&q, t)) got.push_back(x);
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<int>{7, 9}));
  q.Reset({}, {}, 4);
  EXPECT_EQ(q.Next(3), LayerQueue::kNone);
}

TEST(LayerQueueTest, ConcurrentThreadsTakeEachItemExactlyOnce) {
  constexpr int kItems = 2000;
  std::vector<int> items(kItems);
  std::iota(items.begin(), items.end(), 0);
  std::vector<std::uint64_t> work(kItems);
  for (int i = 0; i < kItems; ++i) work[std::size_t(i)] = std::uint64_t(i % 17);
  for (int round = 0; round < 20; ++round) {
    LayerQueue q;
    q.Reset(items, work, 4);
    std::vector<int> taken(kItems, 0);
#pragma omp parallel num_threads(4)
    {
      const int t = omp_get_thread_num();
      for (int x; (x = q.Next(t)) != LayerQueue::kNone;) {
#pragma omp atomic
        ++taken[std::size_t(x)];
      }
    }
    for (int i = 0; i < kItems; ++i) ASSERT_EQ(taken[std::size_t(i)], 1) << "item " << i;
  }
}

}  // namespace
}  // namespace mpm
