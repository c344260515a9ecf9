#include "surface/density_field.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "surface/field_scatter.h"
#include "surface/hot_kernel.h"
#include "surface/slabs.h"
#include "surface/thread_offsets.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr int kL = kFieldScatterWidth;
constexpr int kScatterNodes = kFieldScatterNodes;

// Contiguous share of [0, n) of thread t out of nt; the same split in every pass.
inline void Chunk(std::size_t n, int t, int nt, std::size_t* begin, std::size_t* end) {
  *begin = n * t / nt;
  *end = n * (t + 1) / nt;
}

// Adds ni x nj rows of kCount scatter-buffer nodes starting at `src` into a block's values.
template <int kCount>
inline void AddRows(const float* src, int ni, int nj, float* sum) {
  for (int i = 0; i < ni; ++i)
    for (int j = 0; j < nj; ++j) {
      const float* row = src + (i * kL + j) * kL;
      float* out = sum + FieldNodeInBlock(i, j, 0);
      for (int k = 0; k < kCount; ++k) out[k] += row[k];
    }
}

// Adds the weights of the particle at internal grid coordinate xyz, whose stencil base lies in
// the block starting at node `origin`, into that block's scatter buffer; returns its reach bits.
inline int SplatParticle(const std::array<float, 3>& xyz, const Vec3i& origin, float* buf) {
  float w[3][3];
  int lb[3];
  for (int a = 0; a < 3; ++a) lb[a] = AxisWeights(xyz[a], &w[a][0], &w[a][1], &w[a][2]) - origin(a);
  return AddStencil(w, lb, buf);
}

// Splats `count` particles (internal grid coordinates) whose stencil bases lie in the block
// starting at node `origin` into its scatter buffer; returns the union of their reach bits.
MPM_SURFACE_KERNEL int SplatBlock(const std::array<float, 3>* g, std::uint32_t count,
                                  const Vec3i& origin, float* buf) {
  int reach = 0;
  for (std::uint32_t i = 0; i < count; ++i) reach |= SplatParticle(g[i], origin, buf);
  return reach;
}

// Sums into `out` (kFieldBlockNodes) the parts of the scatter buffers src[nb] (nullptr: none)
// of the particle blocks at coord - (nb >> 2, (nb >> 1) & 1, nb & 1) that overlap the block,
// in the order nb = 0..7, times `scale`; sets the smallest and largest value.
MPM_SURFACE_KERNEL void SumBlock(const float* const src[8], float scale, float* out, float* lo,
                                 float* hi) {
  float sum[kFieldBlockNodes] = {};
  for (int nb = 0; nb < 8; ++nb) {
    if (!src[nb]) continue;
    // The source sits one block lower along each axis whose bit is set; only its 2-node
    // overhang reaches this block there.
    const int oi = (nb >> 2) * kW, oj = ((nb >> 1) & 1) * kW;
    const int ni = std::min(kW, kL - oi), nj = std::min(kW, kL - oj);
    const float* start = src[nb] + (oi * kL + oj) * kL;
    if (nb & 1)
      AddRows<kL - kW>(start + kW, ni, nj, sum);
    else
      AddRows<kW>(start, ni, nj, sum);
  }
  float mx = 0, mn = sum[0] * scale;
  for (int i = 0; i < kFieldBlockNodes; ++i) {
    out[i] = sum[i] * scale;
    mx = std::max(mx, out[i]);
    mn = std::min(mn, out[i]);
  }
  *lo = mn;
  *hi = mx;
}

}  // namespace

void DensityField::Configure(const Vec3& extent, int resolution) {
  ConfigureCellSize(extent, extent.maxCoeff() / Real(resolution));
}

void DensityField::ConfigureCellSize(const Vec3& extent, Real cell_size, int reach) {
  reach = std::max(reach, 1);
  if (extent == extent_ && cell_size == h_ && reach == reach_nodes_) return;
  extent_ = extent;
  h_ = cell_size;
  inv_h_ = 1 / h_;
  reach_nodes_ = reach;
  // Room below node 0 for the reach and one more cell of marching cubes.
  node_shift_ = kW * ((reach + 1 + kW - 1) / kW);
  max_grid_ = extent * inv_h_;
  // Internal nodes reach node_shift + ceil(max_grid) + reach + 2 (values, MC cells and the
  // central differences of normals), plus one block of slack.
  for (int a = 0; a < 3; ++a)
    blocks_(a) = ((node_shift_ + static_cast<int>(std::ceil(max_grid_(a))) + reach + 2) >> kFieldBlockBits) + 2;
  slot_of_key_.assign(std::size_t(blocks_.prod()), -1);
  coords_.clear();
}

DensityField::Float3 DensityField::GridCoord(const Vec3& x) const {
  return FieldGridMap{inv_h_, max_grid_, node_shift_, blocks_}.Coord(x);
}

std::uint32_t DensityField::KeyOf(const Float3& g) const {
  Vec3i block;
  return FieldGridMap{inv_h_, max_grid_, node_shift_, blocks_}.KeyOf(g, &block);
}

float DensityField::NodeValue(const Vec3i& node) const {
  const Vec3i n = node + Vec3i::Constant(node_shift_);
  if ((n.array() < 0).any()) return 0;
  const int slot = FindBlock(Vec3i(n(0) >> kFieldBlockBits, n(1) >> kFieldBlockBits,
                                   n(2) >> kFieldBlockBits));
  if (slot < 0) return 0;
  const int m = kW - 1;
  return block_values(slot)[FieldNodeInBlock(n(0) & m, n(1) & m, n(2) & m)];
}

bool DensityField::Splat(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                         const CancelFn& cancelled, float scale) {
  // Reset the table entries of the previous call.
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();

  const bool all = indices.empty();
  const std::size_t n = all ? positions.size() : indices.size();
  constexpr std::uint32_t kSkip = ~std::uint32_t(0);
  keys_.resize(n);
  const int max_threads = omp_get_max_threads();
  new_keys_.resize(max_threads);
  int num_pblocks = 0;
  bool stopped[2] = {false, false};  // per slabbed pass: the interrupt answered true

  // Few particles run on one thread: waking a team costs more than it saves there.
#pragma omp parallel if (n >= kFieldMinParallelParticles)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    std::size_t begin, end;
    Chunk(n, t, nt, &begin, &end);
    // Pass 1: block key per particle; mark the blocks seen first by this thread.
    std::vector<std::uint32_t>& seen = new_keys_[t];
    seen.clear();
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3& x = positions[all ? i : indices[i]];
      if (!x.allFinite()) {
        keys_[i] = kSkip;
        continue;
      }
      const std::uint32_t key = KeyOf(GridCoord(x));
      keys_[i] = key;
      std::atomic_ref<std::int32_t> mark(slot_of_key_[key]);
      std::int32_t expected = -1;
      if (mark.load(std::memory_order_relaxed) == -1 &&
          mark.compare_exchange_strong(expected, -2, std::memory_order_relaxed))
        seen.push_back(key);
    }
#pragma omp barrier
    // Particle blocks numbered in key order (independent of threads and particle order).
#pragma omp single
    {
      num_pblocks = SortedParticleBlocks(nt);
      for (int s = 0; s < num_pblocks; ++s) slot_of_key_[Key(coords_[s])] = s;
      counts_.resize(std::size_t(nt) * num_pblocks);
    }
    // Pass 2: counts per (thread, block); keys become slots.
    std::uint32_t* count = counts_.data() + std::size_t(t) * num_pblocks;
    std::fill(count, count + num_pblocks, 0u);
    for (std::size_t i = begin; i < end; ++i) {
      if (keys_[i] == kSkip) continue;
      const std::uint32_t slot = static_cast<std::uint32_t>(slot_of_key_[keys_[i]]);
      keys_[i] = slot;
      ++count[slot];
    }
#pragma omp barrier
    // Offsets: block-major, thread-minor, so the sort is stable for any thread count.
#pragma omp single
    {
      begin_.resize(num_pblocks + 1);
      CountsToOffsets(counts_.data(), nt, num_pblocks, begin_.data());
      sorted_.resize(begin_[num_pblocks]);
      reach_.resize(num_pblocks);
      scatter_.resize(std::size_t(num_pblocks) * kScatterNodes);
    }
    // Pass 3: scatter grid coordinates into block order.
    for (std::size_t i = begin; i < end; ++i) {
      if (keys_[i] == kSkip) continue;
      sorted_[count[keys_[i]]++] = GridCoord(positions[all ? i : indices[i]]);
    }
#pragma omp barrier
    // Each particle block splats into its own buffer, in particle order.
    const bool scattered = SlabbedFor(num_pblocks, 4, cancelled, &stopped[0], [&](int pb) {
      float* buf = scatter_.data() + std::size_t(pb) * kScatterNodes;
      std::memset(buf, 0, sizeof(float) * kScatterNodes);
      const Vec3i origin = coords_[pb] * kW;
      const int reach = SplatBlock(&sorted_[begin_[pb]], begin_[pb + 1] - begin_[pb], origin, buf);
      reach_[pb] = static_cast<std::uint8_t>(reach);
    });
#pragma omp single
    {
      buffers_.resize(num_pblocks);
      for (int pb = 0; pb < num_pblocks; ++pb) buffers_[pb] = scatter_.data() + std::size_t(pb) * kScatterNodes;
    }
    if (scattered) SumParticleBlocks(num_pblocks, cancelled, &stopped[1], scale);
  }
  if (!stopped[0] && !stopped[1]) return true;
  // Interrupted: no partial field.
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  return false;
}

int DensityField::SortedParticleBlocks(int nt) {
  for (int s = 0; s < nt; ++s) {
    for (std::uint32_t key : new_keys_[s]) {
      const std::int64_t k = key;
      coords_.push_back(Vec3i(static_cast<int>(k / (std::int64_t(blocks_(1)) * blocks_(2))),
                              static_cast<int>((k / blocks_(2)) % blocks_(1)),
                              static_cast<int>(k % blocks_(2))));
    }
  }
  std::sort(coords_.begin(), coords_.end(), [&](const Vec3i& a, const Vec3i& b) { return Key(a) < Key(b); });
  return static_cast<int>(coords_.size());
}

void DensityField::SumParticleBlocks(int num_pblocks, const CancelFn& cancelled, bool* stopped,
                                     float scale) {
  // Grid blocks: the particle blocks, then the +x/+y/+z neighbours their stencils reach.
#pragma omp single
  {
    sources_.assign(num_pblocks, {-1, -1, -1, -1, -1, -1, -1, -1});
    for (int pb = 0; pb < num_pblocks; ++pb) {
      sources_[pb][0] = pb;
      for (int nb = 1; nb < 8; ++nb) {
        if (nb & ~reach_[pb]) continue;
        const Vec3i b = coords_[pb] + Vec3i(nb >> 2, (nb >> 1) & 1, nb & 1);
        std::int32_t& slot = slot_of_key_[Key(b)];
        if (slot < 0) {
          slot = static_cast<std::int32_t>(coords_.size());
          coords_.push_back(b);
          sources_.push_back({-1, -1, -1, -1, -1, -1, -1, -1});
        }
        sources_[slot][nb] = pb;
      }
    }
    values_.resize(coords_.size() * kFieldBlockNodes);
    block_max_.resize(coords_.size());
    block_min_.resize(coords_.size());
  }
  // Each grid block sums the buffers overlapping it, sources in a fixed order.
  const int num_slots = static_cast<int>(coords_.size());
  SlabbedFor(num_slots, 4, cancelled, stopped, [&](int slot) {
    const float* src[8];
    for (int nb = 0; nb < 8; ++nb) src[nb] = sources_[slot][nb] < 0 ? nullptr : buffers_[sources_[slot][nb]];
    SumBlock(src, scale, values_.data() + std::size_t(slot) * kFieldBlockNodes, &block_min_[slot],
             &block_max_[slot]);
  });
}

}  // namespace mpm
