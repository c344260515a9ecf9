#include "core/layer_queue.h"

#include <algorithm>
#include <utility>

namespace mpm {
namespace {

std::uint64_t Pack(std::uint32_t left, std::uint32_t right) {
  return left | std::uint64_t(right) << 32;
}

}  // namespace

void LayerQueue::Reset(std::vector<int> items, const std::vector<std::uint64_t>& work,
                       int threads) {
  items_ = std::move(items);
  if (threads != threads_ || !runs_) runs_ = std::make_unique<Run[]>(std::size_t(threads));
  threads_ = threads;
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < items_.size(); ++i) total += work[i];
  // Item i goes to the run holding the middle of its share of the prefix sum of the work,
  // run floor((before + work / 2) * threads / total): nondecreasing in i, so runs are
  // contiguous. With no work at all, the items are split evenly by count.
  const std::uint64_t n = items_.size(), t_count = std::uint64_t(threads);
  std::vector<std::uint32_t> end(std::size_t(threads), 0);
  std::uint64_t before = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t r = total > 0 ? (2 * before + work[i]) * t_count / (2 * total)
                                      : i * t_count / n;
    end[std::min<std::uint64_t>(r, t_count - 1)] = static_cast<std::uint32_t>(i + 1);
    before += work[i];
  }
  std::uint32_t begin = 0;
  for (int t = 0; t < threads; ++t) {
    end[std::size_t(t)] = std::max(end[std::size_t(t)], begin);
    runs_[std::size_t(t)].range.store(Pack(begin, end[std::size_t(t)]), std::memory_order_relaxed);
    begin = end[std::size_t(t)];
  }
}

bool LayerQueue::Take(int r, bool rightmost, int* item) {
  std::atomic<std::uint64_t>& range = runs_[std::size_t(r)].range;
  std::uint64_t old = range.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint32_t left = static_cast<std::uint32_t>(old), right = old >> 32;
    if (left >= right) return false;
    const std::uint64_t next = rightmost ? Pack(left, right - 1) : Pack(left + 1, right);
    if (range.compare_exchange_weak(old, next, std::memory_order_relaxed)) {
      *item = items_[rightmost ? right - 1 : left];
      return true;
    }
  }
}

int LayerQueue::Next(int t) {
  int item;
  if (Take(t, false, &item)) return item;
  for (;;) {
    int victim = -1;
    std::uint32_t most = 0;
    for (int r = 0; r < threads_; ++r) {
      const std::uint64_t range = runs_[std::size_t(r)].range.load(std::memory_order_relaxed);
      const std::uint32_t left = static_cast<std::uint32_t>(range), right = range >> 32;
      if (right > left && right - left > most) {
        most = right - left;
        victim = r;
      }
    }
    if (victim < 0) return kNone;
    if (Take(victim, true, &item)) return item;
  }
}

}  // namespace mpm
