#include "surface/density_field.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "surface/hot_kernel.h"
#include "surface/slabs.h"
#include "surface/thread_offsets.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr int kL = kFieldBlockWidth + 2;  // scatter buffer width: block + 2-node overhang
// One float of padding: the 4-wide row update of the last row reads and adds 0 one past it.
constexpr int kScatterNodes = kL * kL * kL + 1;
constexpr std::size_t kMinParallelParticles = 16384;  // fewer: one thread
// SplatInOrder: particles per interrupt check of its pass over the particles.
constexpr std::size_t kInterruptSlabParticles = std::size_t(1) << 18;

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

// A DensityField's map from positions to internal grid coordinates and block keys.
struct GridMap {
  Real inv_h;
  Vec3 max_grid;
  int shift;
  Vec3i blocks;
  float AxisCoord(Real x, int a) const {
    return static_cast<float>(std::clamp(x * inv_h, Real(0), max_grid(a)) + shift);
  }
  std::array<float, 3> Coord(const Vec3& x) const { return {AxisCoord(x(0), 0), AxisCoord(x(1), 1), AxisCoord(x(2), 2)}; }
  std::uint32_t KeyOfBlock(const Vec3i& b) const {
    return static_cast<std::uint32_t>((std::int64_t(b(0)) * blocks(1) + b(1)) * blocks(2) + b(2));
  }
  // Key of the block holding g's stencil base (truncation is the floor: g >= shift >= 0.5).
  std::uint32_t KeyOf(const std::array<float, 3>& g, Vec3i* block) const {
    for (int a = 0; a < 3; ++a) (*block)(a) = static_cast<int>(g[a] - 0.5f) >> kFieldBlockBits;
    return KeyOfBlock(*block);
  }
};

// The quadratic B-spline weights of nodes base, base + 1, base + 2 along one axis at internal
// grid coordinate g; returns base.
inline int AxisWeights(float g, float* w0, float* w1, float* w2) {
  const int base = static_cast<int>(g - 0.5f);
  const float f = g - static_cast<float>(base);  // in [0.5, 1.5)
  *w0 = 0.5f * (1.5f - f) * (1.5f - f);
  *w1 = 0.75f - (f - 1) * (f - 1);
  *w2 = 0.5f * (f - 0.5f) * (f - 0.5f);
  return base;
}

// Adds the 27 weights w[0][a] * w[1][b] * w[2][c] of a particle with stencil base lb (nodes in
// its block's scatter buffer `buf`) there; returns the +x / +y / +z neighbour bits its stencil
// reaches (bit 2: x).
inline int AddStencil(const float (&w)[3][3], const int (&lb)[3], float* buf) {
  float* row0 = buf + (lb[0] * kL + lb[1]) * kL + lb[2];
  // 4-wide row updates (the 4th weight is 0; rows and the buffer have room for it). wz is a
  // vector built in registers: stored as floats and loaded as a vector it stalls the load.
  using Float4 = float __attribute__((vector_size(16)));
  const Float4 wz = {w[2][0], w[2][1], w[2][2], 0.f};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      float* row = row0 + (a * kL + b) * kL;
      Float4 v;
      std::memcpy(&v, row, sizeof v);
      v += (w[0][a] * w[1][b]) * wz;
      std::memcpy(row, &v, sizeof v);
    }
  return ((lb[0] >= kW - 2) << 2) | ((lb[1] >= kW - 2) << 1) | (lb[2] >= kW - 2);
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

// SplatInOrder's pass over particles [first, last) on thread t of nt: each particle whose
// block key k has k % nt == t is splatted into that block's buffer in `pool` (allocated and
// zeroed on first touch: its index goes to slot[k], k to `seen`, its reach bits to `reach`).
MPM_SURFACE_KERNEL void SplatOwned(const GridMap& map, std::span<const Vec3> positions,
                                   std::span<const std::uint32_t> indices, std::size_t first,
                                   std::size_t last, int t, int nt, std::int32_t* slot,
                                   std::vector<float>* pool, std::vector<std::uint8_t>* reach,
                                   std::vector<std::uint32_t>* seen) {
  const bool all = indices.empty();
  // Batches of kBatch particles: coordinates and weights in loops the compiler vectorises (the
  // same arithmetic as SplatParticle), then one particle at a time into its buffer.
  constexpr int kBatch = 16;
  alignas(32) Real p[3][kBatch];
  alignas(32) float w[3][3][kBatch];
  alignas(32) int base[3][kBatch], finite[kBatch];
  for (std::size_t i0 = first; i0 < last; i0 += kBatch) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBatch, last - i0));
    for (int b = 0; b < kBatch; ++b) {
      const std::size_t i = i0 + std::min(b, nb - 1);
      const Vec3& x = positions[all ? i : indices[i]];
      for (int a = 0; a < 3; ++a) p[a][b] = x(a);
    }
    for (int b = 0; b < kBatch; ++b)
      finite[b] = std::isfinite(p[0][b]) & std::isfinite(p[1][b]) & std::isfinite(p[2][b]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < kBatch; ++b) {
        // map.Coord, with non-finite coordinates (skipped below) replaced by 0.
        const float g = map.AxisCoord(finite[b] ? p[a][b] : Real(0), a);
        base[a][b] = AxisWeights(g, &w[a][0][b], &w[a][1][b], &w[a][2][b]);
      }
    for (int b = 0; b < nb; ++b) {
      if (!finite[b]) continue;
      const Vec3i block(base[0][b] >> kFieldBlockBits, base[1][b] >> kFieldBlockBits,
                        base[2][b] >> kFieldBlockBits);
      const std::uint32_t key = map.KeyOfBlock(block);
      if (nt > 1 && int(key % std::uint32_t(nt)) != t) continue;
      std::int32_t& s = slot[key];
      if (s < 0) {
        s = static_cast<std::int32_t>(reach->size());
        seen->push_back(key);
        reach->push_back(0);
        pool->resize(pool->size() + kScatterNodes, 0.f);
      }
      const float pw[3][3] = {{w[0][0][b], w[0][1][b], w[0][2][b]},
                              {w[1][0][b], w[1][1][b], w[1][2][b]},
                              {w[2][0][b], w[2][1][b], w[2][2][b]}};
      const int lb[3] = {base[0][b] & (kW - 1), base[1][b] & (kW - 1), base[2][b] & (kW - 1)};
      const std::uint8_t bits =
          static_cast<std::uint8_t>(AddStencil(pw, lb, pool->data() + std::size_t(s) * kScatterNodes));
      // Written only when it changes (rarely): the threads' small reach arrays may share a
      // cache line, and a write per particle would make the other thread's line bounce.
      std::uint8_t& r = (*reach)[s];
      if ((r | bits) != r) r |= bits;
    }
  }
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
  return GridMap{inv_h_, max_grid_, node_shift_, blocks_}.Coord(x);
}

std::uint32_t DensityField::KeyOf(const Float3& g) const {
  Vec3i block;
  return GridMap{inv_h_, max_grid_, node_shift_, blocks_}.KeyOf(g, &block);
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
#pragma omp parallel if (n >= kMinParallelParticles)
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

bool DensityField::SplatInOrder(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                                const CancelFn& cancelled, float scale) {
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  const std::size_t n = indices.empty() ? positions.size() : indices.size();
  const int max_threads = omp_get_max_threads();
  new_keys_.resize(max_threads);
  pools_.resize(max_threads);
  pool_reach_.resize(max_threads);
  const GridMap map{inv_h_, max_grid_, node_shift_, blocks_};
  int num_pblocks = 0;
  bool stopped[2] = {false, false};  // per pass: the interrupt answered true
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    new_keys_[t].clear();
    pools_[t].clear();
    pool_reach_[t].clear();
    // Every thread reads every particle and splats those of the blocks it owns (key % nt), in
    // particle order: each buffer sums its particles in the order Splat's stable sort gives.
    const std::size_t run = cancelled ? kInterruptSlabParticles : std::max<std::size_t>(n, 1);
    for (std::size_t first = 0; first < n; first += run) {
      if (cancelled) {
#pragma omp single
        stopped[0] = cancelled();
        if (stopped[0]) break;
      }
      SplatOwned(map, positions, indices, first, std::min(n, first + run), t, nt, slot_of_key_.data(),
                 &pools_[t], &pool_reach_[t], &new_keys_[t]);
      // Every thread has read stopped[0] before the next check writes it.
      if (cancelled) {
#pragma omp barrier
      }
    }
#pragma omp barrier
    // Particle blocks in key order, their buffers in their owners' pools.
#pragma omp single
    if (!stopped[0]) {
      num_pblocks = SortedParticleBlocks(nt);
      buffers_.resize(num_pblocks);
      reach_.resize(num_pblocks);
      for (int pb = 0; pb < num_pblocks; ++pb) {
        const std::int64_t key = Key(coords_[pb]);
        const int owner = static_cast<int>(key % nt);
        std::int32_t& slot = slot_of_key_[key];
        buffers_[pb] = pools_[owner].data() + std::size_t(slot) * kScatterNodes;
        reach_[pb] = pool_reach_[owner][slot];
        slot = pb;
      }
    }
    if (!stopped[0]) SumParticleBlocks(num_pblocks, cancelled, &stopped[1], scale);
  }
  if (!stopped[0] && !stopped[1]) return true;
  // Interrupted: no partial field (blocks touched before the stop are in new_keys_).
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  for (const std::vector<std::uint32_t>& keys : new_keys_)
    for (std::uint32_t key : keys) slot_of_key_[key] = -1;
  coords_.clear();
  sources_.clear();
  return false;
}

}  // namespace mpm
