// DensityField::SplatInOrder: the quadratic B-spline splat without binning. Every thread reads
// every particle, in input order, and splats those of the blocks it owns (block key % threads)
// into per-block buffers: Splat's scatter buffers (field_scatter.h) where blocks hold few
// particles, and where they hold many, z-copies (below) that each thread adds into scatter
// buffers once all particles are in. The grid blocks then sum those as Splat's do. Each buffer
// is written by one thread, its particles in input order, and the choice depends on the input
// only: the field is bitwise identical for any thread count.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "surface/density_field.h"
#include "surface/field_scatter.h"
#include "surface/hot_kernel.h"

namespace mpm {
namespace {

constexpr int kW = kFieldBlockWidth;
constexpr int kL = kFieldScatterWidth;
// Particles per interrupt check of the pass over the particles.
constexpr std::size_t kInterruptSlabParticles = std::size_t(1) << 18;

// A particle block's z-copies: copy k (k in [0, W)) holds the sums over the block's particles
// whose stencil starts at z node k, as rows (x in [0, L), y in [0, L + 1)) of 4 floats, nodes
// k .. k + 3 along z (node k + 3 is outside every such stencil and stays 0). Consecutive y
// rows are adjacent, so a particle adds its 3 x 3 x 3 stencil as 3 runs of 16 floats (y rows
// lb .. lb + 3 of one x row; the 4th y row gets zero weights, hence the extra row), and every
// run is read and written at the same addresses for the same z base: no partial overlap of a
// store and the next particle's load. Kept zeroed between calls.
constexpr int kCopyRows = kL + 1;
constexpr int kCopyFloats = kL * kCopyRows * 4;
constexpr int kZCopyFloats = kW * kCopyFloats;
static_assert(kZCopyFloats == kFieldZCopyFloats);
// A block's bits in SplatOwned's `reach`: 0..2 the neighbours reached (bit 2: +x), from
// kCopyBit on the z-copies used (bit kCopyBit + k: copy k).
constexpr int kCopyBit = 8;

// z-copies pay where blocks hold many particles: they cost a pass over 14 KB per block
// (FlattenZCopies) and save about a quarter of a particle's cost (6 row updates of 8 floats
// instead of 9 of 4, no partial overlaps). SplatInOrder uses them when its particles number at
// least kZCopyParticles per block, the blocks counted over every kSampleStride-th particle
// (which can only undercount them): the ball of surface_bench holds 1,600 particles a block,
// the seed's bunny after 60 frames about 60.
constexpr std::size_t kZCopyParticles = 768;
constexpr std::size_t kSampleStride = 128;

using Float8 = float __attribute__((vector_size(32)));

// Nodes 0, 1, 2 of one axis's quadratic B-spline weights (node 3: 0), as splatted: f is the
// internal grid coordinate minus the stencil base, in [0.5, 1.5).
[[gnu::always_inline]] inline Float8 AxisWeights2(float f) {
  constexpr Float8 kA{1.5f, -1, -0.5f, 0, 1.5f, -1, -0.5f, 0}, kS{-1, 1, 1, 0, -1, 1, 1, 0};
  constexpr Float8 kC0{0, 0.75f, 0, 0, 0, 0.75f, 0, 0}, kC2{0.5f, -1, 0.5f, 0, 0.5f, -1, 0.5f, 0};
  const Float8 d = kA + kS * f;  // 1.5 - f, f - 1, f - 0.5, 0
  return kC0 + kC2 * (d * d);    // 0.5 (1.5 - f)^2, 0.75 - (f - 1)^2, 0.5 (f - 0.5)^2, 0
}

// The pass over particles [first, last) on thread t of nt: each particle whose block key k has
// k % nt == t is added into that block's z-copies (kZCopies) or scatter buffer in `buffers` (a
// block's first particle takes the next block there, zeroed, its key goes to `seen` and its
// index to slot[k]); `reach`, one entry per block, gets each block's bits: the +x / +y / +z
// neighbours its stencils reach and the z-copies used (kCopyBit).
template <bool kZCopies>
MPM_SURFACE_KERNEL void SplatOwned(const FieldGridMap& map, std::span<const Vec3> positions,
                                   std::span<const std::uint32_t> indices, std::size_t first,
                                   std::size_t last, int t, int nt, std::int32_t* slot,
                                   std::vector<float>* buffers, std::vector<std::uint16_t>* reach,
                                   std::vector<std::uint32_t>* seen) {
  const bool all = indices.empty();
  const std::uint32_t by = static_cast<std::uint32_t>(map.blocks(1));
  const std::uint32_t bz = static_cast<std::uint32_t>(map.blocks(2));
  // Batches of kBatch particles: coordinates, x weights, keys and offsets in loops the compiler
  // vectorises, then one particle at a time into its block.
  constexpr int kBatch = 16;
  alignas(32) Real p[3][kBatch];
  alignas(32) float frac[3][kBatch], w[3][3][kBatch];  // w[axis][node][particle]
  alignas(32) int base[3][kBatch], finite[kBatch], offset[kBatch], bits[kBatch];
  alignas(32) std::uint32_t key[kBatch];
  for (std::size_t i0 = first; i0 < last; i0 += kBatch) {
    const int nb = static_cast<int>(std::min<std::size_t>(kBatch, last - i0));
    for (int b = 0; b < kBatch; ++b) {
      const std::size_t i = i0 + std::min(b, nb - 1);
      const Vec3& x = positions[all ? i : indices[i]];
      for (int a = 0; a < 3; ++a) p[a][b] = x(a);
    }
    for (int b = 0; b < kBatch; ++b)
      finite[b] = std::isfinite(p[0][b]) & std::isfinite(p[1][b]) & std::isfinite(p[2][b]);
    // Stencil bases and offsets; the weights along x (z-copies), or along every axis.
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < kBatch; ++b) {
        // map.Coord, with non-finite coordinates (skipped below) replaced by 0.
        const float g = map.AxisCoord(finite[b] ? p[a][b] : Real(0), a);
        float w0, w1, w2;
        base[a][b] = AxisWeights(g, &w0, &w1, &w2);
        frac[a][b] = g - static_cast<float>(base[a][b]);  // in [0.5, 1.5)
        if (a == 0 || !kZCopies) w[a][0][b] = w0, w[a][1][b] = w1, w[a][2][b] = w2;
      }
    for (int b = 0; b < kBatch; ++b) {
      const int m = kW - 1;
      // map.KeyOfBlock in 32 bits (the same key: the table has fewer than 2^32 entries).
      key[b] = (std::uint32_t(base[0][b] >> kFieldBlockBits) * by + std::uint32_t(base[1][b] >> kFieldBlockBits)) * bz +
               std::uint32_t(base[2][b] >> kFieldBlockBits);
      if (kZCopies) offset[b] = (base[2][b] & m) * kCopyFloats + ((base[0][b] & m) * kCopyRows + (base[1][b] & m)) * 4;
      bits[b] = ((base[0][b] & m) >= kW - 2) << 2 | ((base[1][b] & m) >= kW - 2) << 1 | ((base[2][b] & m) >= kW - 2) |
                (kZCopies ? 1 << (kCopyBit + (base[2][b] & m)) : 0);
    }
    for (int b = 0; b < nb; ++b) {
      if (!finite[b]) continue;
      const std::uint32_t k = key[b];
      if (nt > 1 && int(k % std::uint32_t(nt)) != t) continue;
      std::int32_t& s = slot[k];
      if (s < 0) {
        s = static_cast<std::int32_t>(reach->size());
        seen->push_back(k);
        reach->push_back(0);
        if (kZCopies) {
          const std::size_t need = reach->size() * kZCopyFloats;
          if (buffers->size() < need) buffers->resize(need, 0.f);
        } else {
          buffers->resize(buffers->size() + kFieldScatterNodes, 0.f);
        }
      }
      if (kZCopies) {
        float* run = buffers->data() + std::size_t(s) * kZCopyFloats + offset[b];
        // y rows 0, 1 and 2, 3 of the stencil (z weights in each row's 4 lanes; row 3: 0).
        const Float8 wz = AxisWeights2(frac[2][b]);
        const Float8 wy = AxisWeights2(frac[1][b]);
        const Float8 y01 = __builtin_shufflevector(wy, wy, 0, 0, 0, 0, 1, 1, 1, 1) * wz;
        const Float8 y23 = __builtin_shufflevector(wy, wy, 2, 2, 2, 2, 3, 3, 3, 3) * wz;
        for (int a = 0; a < 3; ++a) {
          float* r = run + a * kCopyRows * 4;
          Float8 lo, hi;
          std::memcpy(&lo, r, sizeof lo);
          std::memcpy(&hi, r + 8, sizeof hi);
          lo += w[0][a][b] * y01;
          hi += w[0][a][b] * y23;
          std::memcpy(r, &lo, sizeof lo);
          std::memcpy(r + 8, &hi, sizeof hi);
        }
      } else {
        const float pw[3][3] = {{w[0][0][b], w[0][1][b], w[0][2][b]},
                                {w[1][0][b], w[1][1][b], w[1][2][b]},
                                {w[2][0][b], w[2][1][b], w[2][2][b]}};
        const int lb[3] = {base[0][b] & (kW - 1), base[1][b] & (kW - 1), base[2][b] & (kW - 1)};
        AddStencil(pw, lb, buffers->data() + std::size_t(s) * kFieldScatterNodes);
      }
      // Written only when it changes (rarely): the threads' small reach arrays may share a
      // cache line, and a write per particle would make the other thread's line bounce.
      std::uint16_t& r = (*reach)[s];
      if ((r | bits[b]) != r) r |= static_cast<std::uint16_t>(bits[b]);
    }
  }
}

// A block's scatter buffer (kFieldScatterNodes floats, every node written) from its z-copies
// used (bit k of `used`: copy k; the others hold zeros): node z of row (x, y) sums copy z - m's
// node m for m = 2, 1, 0 in that order. Each copy adds its rows as whole 4-node rows at z
// offset k (its node 3 is 0; the last row's reaches the padding float). Zeroes those copies.
MPM_SURFACE_KERNEL void FlattenZCopies(float* zcopies, unsigned used, float* out) {
  using Float4 = float __attribute__((vector_size(16)));
  std::memset(out, 0, sizeof(float) * kFieldScatterNodes);
  for (int k = 0; k < kW; ++k) {
    if (!(used >> k & 1)) continue;
    float* copy = zcopies + k * kCopyFloats;
    for (int x = 0; x < kL; ++x)
      for (int y = 0; y < kL; ++y) {
        float* dst = out + (x * kL + y) * kL + k;
        Float4 a, b;
        std::memcpy(&a, dst, sizeof a);
        std::memcpy(&b, copy + (x * kCopyRows + y) * 4, sizeof b);
        a += b;
        std::memcpy(dst, &a, sizeof a);
      }
    std::memset(copy, 0, sizeof(float) * kCopyFloats);
  }
}

// Whether n particles (positions[indices[i]], or all) are at least kZCopyParticles per block of
// those that every kSampleStride-th of them reaches (slot entries marked -2 meanwhile, their keys
// in *marked, then reset to -1).
bool ManyPerBlock(const FieldGridMap& map, std::span<const Vec3> positions,
                  std::span<const std::uint32_t> indices, std::size_t n, std::int32_t* slot,
                  std::vector<std::uint32_t>* marked) {
  marked->clear();
  for (std::size_t i = 0; i < n; i += kSampleStride) {
    const Vec3& x = positions[indices.empty() ? i : indices[i]];
    if (!x.allFinite()) continue;
    Vec3i block;
    const std::uint32_t key = map.KeyOf(map.Coord(x), &block);
    if (slot[key] == -1) {
      slot[key] = -2;
      marked->push_back(key);
    }
  }
  for (std::uint32_t key : *marked) slot[key] = -1;
  return n >= kZCopyParticles * marked->size();
}

}  // namespace

bool DensityField::SplatInOrder(std::span<const Vec3> positions, std::span<const std::uint32_t> indices,
                                const CancelFn& cancelled, float scale) {
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  coords_.clear();
  sources_.clear();
  const std::size_t n = indices.empty() ? positions.size() : indices.size();
  const int max_threads = omp_get_max_threads();
  new_keys_.resize(max_threads);
  pools_.resize(max_threads);
  zcopies_.resize(max_threads);
  pool_reach_.resize(max_threads);
  const FieldGridMap map{inv_h_, max_grid_, node_shift_, blocks_};
  const bool zcopies = ManyPerBlock(map, positions, indices, n, slot_of_key_.data(), &sampled_keys_);
  int num_pblocks = 0;
  bool stopped[2] = {false, false};  // per pass: the interrupt answered true
#pragma omp parallel if (n >= kFieldMinParallelParticles)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    new_keys_[t].clear();
    pool_reach_[t].clear();
    if (!zcopies) pools_[t].clear();
    const std::size_t run = cancelled ? kInterruptSlabParticles : std::max<std::size_t>(n, 1);
    for (std::size_t first = 0; first < n; first += run) {
      if (cancelled) {
#pragma omp single
        stopped[0] = cancelled();
        if (stopped[0]) break;
      }
      if (zcopies)
        SplatOwned<true>(map, positions, indices, first, std::min(n, first + run), t, nt, slot_of_key_.data(),
                         &zcopies_[t], &pool_reach_[t], &new_keys_[t]);
      else
        SplatOwned<false>(map, positions, indices, first, std::min(n, first + run), t, nt, slot_of_key_.data(),
                          &pools_[t], &pool_reach_[t], &new_keys_[t]);
      // Every thread has read stopped[0] before the next check writes it.
      if (cancelled) {
#pragma omp barrier
      }
    }
    // This thread's z-copies into scatter buffers (grown, never shrunk: every node is written).
    if (zcopies && !stopped[0]) {
      const std::size_t used = pool_reach_[t].size();
      if (pools_[t].size() < used * kFieldScatterNodes) pools_[t].resize(used * kFieldScatterNodes);
      for (std::size_t s = 0; s < used; ++s)
        FlattenZCopies(zcopies_[t].data() + s * kZCopyFloats, pool_reach_[t][s] >> kCopyBit,
                       pools_[t].data() + s * kFieldScatterNodes);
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
        buffers_[pb] = pools_[owner].data() + std::size_t(slot) * kFieldScatterNodes;
        reach_[pb] = static_cast<std::uint8_t>(pool_reach_[owner][slot] & 7);
        slot = pb;
      }
    }
    if (!stopped[0]) SumParticleBlocks(num_pblocks, cancelled, &stopped[1], scale);
  }
  if (!stopped[0] && !stopped[1]) return true;
  // Interrupted: no partial field (blocks touched before the stop are in new_keys_), and the
  // z-copies zeroed for the next call.
  for (const Vec3i& b : coords_) slot_of_key_[Key(b)] = -1;
  for (const std::vector<std::uint32_t>& keys : new_keys_)
    for (std::uint32_t key : keys) slot_of_key_[key] = -1;
  for (int t = 0; t < max_threads; ++t)
    if (zcopies && stopped[0])
      std::fill_n(zcopies_[t].begin(), pool_reach_[t].size() * kZCopyFloats, 0.f);
  coords_.clear();
  sources_.clear();
  return false;
}

}  // namespace mpm
