// Hands the block layers of one transfer phase (transfer.cc) to the threads of an OpenMP
// region. Each thread starts on its own contiguous run of layers, split at the quantiles of
// the layers' work, and takes them left to right, so the grid layers that neighbouring
// particle layers share, and the particles of a layer from one phase to the next, stay in
// one core's caches. A thread whose run is done takes the rightmost layer of the run with the
// most layers left, which keeps the phase balanced to about one layer.
//
// Which thread takes which layer varies from run to run; the transfers' results do not, as
// every node sums its sources in a fixed order whoever computes them.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace mpm {

class LayerQueue {
 public:
  static constexpr int kNone = std::numeric_limits<int>::min();  // all items are taken

  // Items in x order (layer indices; any ints but kNone) with their work (any unit, >= 0),
  // split into `threads` (>= 1) contiguous runs. Not thread-safe: call before the region.
  void Reset(std::vector<int> items, const std::vector<std::uint64_t>& work, int threads);

  // The next item for thread `t` in [0, threads), or kNone when all are taken; every item is
  // handed out exactly once. Thread-safe.
  int Next(int t);

 private:
  // Items [left, right) of a run not yet taken, packed as left | right << 32, on its own
  // cache line.
  struct alignas(64) Run {
    std::atomic<std::uint64_t> range{0};
  };
  // Takes the leftmost (or rightmost) item of run r; false when the run is empty.
  bool Take(int r, bool rightmost, int* item);

  std::vector<int> items_;
  std::unique_ptr<Run[]> runs_;
  int threads_ = 0;
};

}  // namespace mpm
